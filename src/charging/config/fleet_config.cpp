#include "charging/config/fleet_config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "config/limits.hpp"
#include "config/read_file.hpp"
#include "config/seeds.hpp"
#include "ocpp/charging_limit.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

std::string Resolve(const fs::path& base, const std::string& p) {
  if (p.empty()) return p;
  const fs::path path(p);
  return (path.is_absolute() ? path : base / path).lexically_normal().string();
}

// Fails unless the input file named by `key` (optional) opens, so the error names the key (or
// the --set that gave it) and how a relative path resolved. Called once the whole config has
// been read: a bad key elsewhere is reported first, as before any file is read.
void RequireInputFile(const ConfigNode& n, const std::string& key, const fs::path& base) {
  const std::string given = n.String(key, "");
  if (given.empty()) return;
  const std::string how = fs::path(given).is_absolute()
                              ? ""
                              : "'" + given + "' resolved against the config's folder " +
                                    fs::absolute(base).lexically_normal().string();
  if (const std::string why = WhyCannotRead(Resolve(base, given), how); !why.empty()) n.Fail(key, why);
}

// A scalar or a list of scalars, cycled over the stations.
std::vector<std::string> Names(const ConfigNode& node, const std::string& key) {
  if (!node.IsSequence(key)) return {node.String(key)};
  std::vector<std::string> out;
  for (const auto& item : node.yaml()[key]) {
    if (!item.IsScalar()) node.Fail(key, "expected a name or a list of names");
    out.push_back(item.Scalar());
  }
  if (out.empty()) node.Fail(key, "expected a non-empty list");
  return out;
}

std::vector<double> Numbers(const ConfigNode& node, const std::string& key, double fallback) {
  if (!node.Has(key)) return {fallback};
  std::vector<double> v = node.Doubles(key);
  if (v.empty()) node.Fail(key, "expected a number or a non-empty list of numbers");
  return v;
}

void ReadFleetSection(const ConfigNode& n, const fs::path& base, FleetConfig* c) {
  c->fleet_id = n.Int("id", c->fleet_id);
  // Range-checked as int64 before the narrowing cast, so 2^32 + 8 is refused, not read as 8.
  const int64_t stations = n.Int("stations", c->stations);
  if (stations < 1) n.Fail("stations", "expected an integer >= 1");
  n.RequireAtMost("stations", static_cast<double>(stations), limits::kMaxStations, "stations");
  c->stations = static_cast<int>(stations);
  c->horizon = n.Int("horizon", c->horizon);
  if (c->horizon < 0) n.Fail("horizon", "expected a slot >= 0");
  n.RequireAtMost("horizon", static_cast<double>(c->horizon), static_cast<double>(limits::kMaxAbsoluteSlot - 1), "(absolute slot)");
  const int64_t slots = n.Int("slots", c->slots);
  if (slots < 1) n.Fail("slots", "expected an integer >= 1");
  n.RequireAtMost("slots", static_cast<double>(slots), limits::kMaxHorizonSlots, "slots");
  c->slots = static_cast<int>(slots);
  LocalTime start;
  std::string error;
  if (!ParseLocalTime(n.String("start", "2023-06-05"), &start, &error)) n.Fail("start", error);
  if (start.minute_of_day % kSlotMinutes != 0) n.Fail("start", "expected a time on a 15-min boundary");
  c->clock = ScenarioClock(start);
  c->seed = static_cast<uint64_t>(n.Int("seed", static_cast<int64_t>(c->seed)));
  c->sessions_file = Resolve(base, n.String("sessions_file", ""));
  c->warm_start = n.Bool("warm_start", c->warm_start);
  c->warm_max_iterations = n.Int("warm_max_iterations", c->warm_max_iterations);
  c->fill_start = n.Bool("fill_start", c->fill_start);
  c->idle_stop = n.Bool("idle_stop", c->idle_stop);
  c->arrival_max_iterations = n.Int("arrival_max_iterations", c->arrival_max_iterations);
  if (c->arrival_max_iterations < 0)
    n.Fail("arrival_max_iterations", "expected an integer >= 0 (0: fleet.warm_max_iterations)");
  const std::string arrivals = n.String("arrivals", ToString(c->arrivals));
  if (arrivals == "plugged_in") c->arrivals = ArrivalInfo::kPluggedIn;
  else if (arrivals == "known") c->arrivals = ArrivalInfo::kKnown;
  else if (arrivals == "forecast") c->arrivals = ArrivalInfo::kForecast;
  else n.Fail("arrivals", "expected 'plugged_in' (the EVs plugged in at k), 'known' (reservations) or 'forecast' "
                          "(plugged_in hedged by the site's arrival statistics), got '" + arrivals + "'");
  c->forecast.reserve_share = n.Double("forecast_reserve_share", c->forecast.reserve_share);
  if (!(c->forecast.reserve_share >= 0.0 && c->forecast.reserve_share <= 1.0))
    n.Fail("forecast_reserve_share", "expected a share in [0, 1] of the forecast load kept free");
  c->forecast.congestion_eur_per_kwh = n.Double("forecast_congestion_eur_per_kwh", c->forecast.congestion_eur_per_kwh);
  if (!(c->forecast.congestion_eur_per_kwh >= 0.0 && c->forecast.congestion_eur_per_kwh <= 10.0))
    n.Fail("forecast_congestion_eur_per_kwh", "expected a price in [0, 10] EUR per kWh at full forecast congestion");
  if (c->warm_max_iterations < 0) n.Fail("warm_max_iterations", "expected an integer >= 0 (0: termination.max_iterations)");
  n.RejectUnknownKeys();
}

void ReadDataSection(const ConfigNode& n, const fs::path& base, DataFiles* d) {
  d->dir = n.String("dir", d->dir);
  d->day_ahead = n.String("day_ahead", d->day_ahead);
  d->house_loads = n.String("house_loads", d->house_loads);
  d->house_loads_year = static_cast<int>(n.Int("house_loads_year", d->house_loads_year));
  d->ev_specs = n.String("ev_specs", d->ev_specs);
  d->arrival_weekday = n.String("arrival_weekday", d->arrival_weekday);
  d->arrival_weekend = n.String("arrival_weekend", d->arrival_weekend);
  d->energy_demand = n.String("energy_demand", d->energy_demand);
  d->connection_time = n.String("connection_time", d->connection_time);
  d->time_of_stay = n.String("time_of_stay", d->time_of_stay);
  if (n.Has("tariffs")) {
    const ConfigNode t = n.Child("tariffs");
    d->tariffs.clear();
    for (const auto& kv : t.yaml()) {
      const std::string name = kv.first.as<std::string>();
      if (name == kDayAheadTariff) t.Fail(name, "expected a TOU tariff name; nl_day_ahead is built in");
      d->tariffs[name] = t.String(name);
    }
  }
  n.RejectUnknownKeys();
  d->dir = Resolve(base, d->dir);
}

// station.charger_*: each station's charger as an actuator (ocpp/charging_limit.hpp), cycled
// over the stations like the other station keys; `exact` (the default): the model's own.
std::vector<std::optional<ocpp::ChargerResolution>> ReadChargerResolutions(const ConfigNode& n, int stations) {
  const auto units = n.Has("charger_unit") ? Names(n, "charger_unit") : std::vector<std::string>{"exact"};
  const auto phases = Numbers(n, "charger_phases", 3);
  const auto volts = Numbers(n, "charger_voltage_v", 230.0);
  const auto min_current = Numbers(n, "charger_min_current_a", 0.0);
  for (const auto& u : units)
    if (u != "exact" && u != "W" && u != "A")
      n.Fail("charger_unit", "expected exact (the model's actuator), W or A (the charger's chargingRateUnit), got '" + u + "'");
  for (double v : phases)
    if (v != 1 && v != 3) n.Fail("charger_phases", "expected 1 or 3 phases (as ocpp.phases)");
  for (double v : volts)
    if (!(v > 0 && v <= 1000)) n.Fail("charger_voltage_v", "expected a phase voltage in (0, 1000] V");
  for (double v : min_current)
    if (!(v >= 0 && v <= 80)) n.Fail("charger_min_current_a", "expected a current in [0, 80] A per phase (0: off)");
  std::vector<std::optional<ocpp::ChargerResolution>> out;
  for (int i = 0; i < stations; ++i) {
    const std::string& u = units[i % units.size()];
    if (u == "exact") out.emplace_back();
    else out.push_back(ocpp::ChargerResolution{u == "W" ? ocpp::RateUnit::kW : ocpp::RateUnit::kA,
                                               static_cast<int>(phases[i % phases.size()]), volts[i % volts.size()],
                                               min_current[i % min_current.size()]});
  }
  return out;
}

void ReadStationSection(const ConfigNode& n, FleetConfig* c) {
  const StationSpec defaults;
  const auto p_max = Numbers(n, "p_max_kw", defaults.p_max_kw);
  const auto eta = Numbers(n, "eta", defaults.eta);
  const auto gamma = Numbers(n, "gamma", defaults.gamma);
  const auto weight = Numbers(n, "energy_weight", defaults.energy_weight);
  const auto unserved = Numbers(n, "unserved_eur_per_kwh", defaults.unserved_eur_per_kwh);
  const auto priority = Numbers(n, "departure_priority", defaults.departure_priority);
  const auto priority_slots = Numbers(n, "departure_priority_slots", defaults.departure_priority_slots);
  const auto tariffs = n.Has("tariff") ? Names(n, "tariff") : std::vector<std::string>{kDayAheadTariff};
  for (double v : p_max) if (!(v > 0)) n.Fail("p_max_kw", "expected powers > 0 (kW)");
  for (double v : p_max) n.RequireAtMost("p_max_kw", v, limits::kMaxChargerKw, "kW");
  for (double v : eta) if (!(v > 0 && v <= 1)) n.Fail("eta", "expected efficiencies in (0, 1]");
  for (double v : gamma) if (!(v > 0)) n.Fail("gamma", "expected weights > 0 (strict convexity)");
  for (double v : weight)
    if (!(v > 0) || !std::isfinite(v)) n.Fail("energy_weight", "expected finite weights > 0 (per kWh^2)");
  for (double v : unserved)
    if (!(v > 0) || !std::isfinite(v))
      n.Fail("unserved_eur_per_kwh", "expected finite values > 0 (EUR per kWh of unserved energy)");
  for (double v : priority)
    if (!(v >= 0) || !std::isfinite(v)) n.Fail("departure_priority", "expected finite values >= 0");
  for (double v : priority_slots)
    if (!(v >= 0 && v <= limits::kMaxHorizonSlots && v == std::floor(v)))
      n.Fail("departure_priority_slots", "expected whole numbers of slots in [0, " +
                                             std::to_string(limits::kMaxHorizonSlots) + "] (0: the whole horizon)");
  for (const auto& t : tariffs)
    if (t != kDayAheadTariff && t != kGridSignalTariff && !c->data.tariffs.count(t))
      n.Fail("tariff", "expected nl_day_ahead, grid_signal or a tariff of data.tariffs, got '" + t + "'");
  const std::string penalty = n.String("penalty", ToString(c->station_penalty.kind));
  if (penalty == "hinge") c->station_penalty.kind = PenaltyKind::kHinge;
  else if (penalty == "squared_hinge") c->station_penalty.kind = PenaltyKind::kSquaredHinge;
  else if (penalty == "exact") c->station_penalty.kind = PenaltyKind::kExact;
  else n.Fail("penalty", "expected 'exact' (0 <= x <= p_max held exactly), 'squared_hinge' or 'hinge', got '" + penalty + "'");
  c->station_penalty.weight = n.Double("penalty_weight", c->station_penalty.weight);
  if (!(c->station_penalty.weight > 0)) n.Fail("penalty_weight", "expected a weight > 0");
  const auto chargers = ReadChargerResolutions(n, c->stations);
  n.RejectUnknownKeys();
  c->station_specs.clear();
  for (int i = 0; i < c->stations; ++i)
    c->station_specs.push_back({p_max[i % p_max.size()], eta[i % eta.size()], gamma[i % gamma.size()],
                                tariffs[i % tariffs.size()], weight[i % weight.size()],
                                unserved[i % unserved.size()], priority[i % priority.size()],
                                static_cast<int>(priority_slots[i % priority_slots.size()]), chargers[i]});
}

void ReadGridSection(const ConfigNode& n, FleetConfig* c) {
  const std::string mode = n.String("mode", ToString(c->grid.mode));
  if (mode == "capacity") c->grid.mode = GridMode::kCapacity;
  else if (mode == "tracking") c->grid.mode = GridMode::kTracking;
  else n.Fail("mode", "expected 'capacity' or 'tracking'");
  c->grid.quadratic = n.Double("quadratic", c->grid.quadratic);
  if (!(c->grid.quadratic > 0)) n.Fail("quadratic", "expected a weight > 0 (strict convexity)");
  c->grid.sigma_g = n.Double("sigma_g", c->grid.mode == GridMode::kCapacity ? 10.0 : 0.0);
  if (c->grid.sigma_g < 0) n.Fail("sigma_g", "expected a weight >= 0");
  if (c->grid.mode == GridMode::kTracking && n.Has("sigma_g") && c->grid.sigma_g != 0)
    n.Fail("sigma_g", "tracking mode has no sigma_g (it is capacity mode's penalty on s < 0)");
  const std::string cap = n.String("cap", c->grid.exact_cap ? "exact" : "soft");
  if (cap != "exact" && cap != "soft")
    n.Fail("cap", "expected 'exact' (no slot planned over P(t)) or 'soft' (sigma_g's penalty), got '" + cap + "'");
  if (c->grid.mode == GridMode::kTracking && cap == "exact" && n.Has("cap"))
    n.Fail("cap", "tracking mode has no cap (P is a setpoint there)");
  c->grid.exact_cap = c->grid.mode == GridMode::kCapacity && cap == "exact";
  if (c->grid.exact_cap && !(c->grid.sigma_g > 0)) n.Fail("sigma_g", "an exact cap needs sigma_g > 0 (its multipliers' weight)");
  c->supply.transformer_kw = n.Double("transformer_kw", c->supply.transformer_kw);
  n.RequireAtMost("transformer_kw", c->supply.transformer_kw, limits::kMaxTransformerKw, "kW");
  const int64_t households = n.Int("households", c->supply.households);
  if (households < 0) n.Fail("households", "expected an integer >= 0");
  n.RequireAtMost("households", static_cast<double>(households), limits::kMaxHouseholds, "");
  c->supply.households = static_cast<int>(households);
  const std::string signals = n.String("signals", "file");
  if (signals == "openadr3") c->signals = SignalSource::kOpenAdr3;
  else if (signals != "file")
    n.Fail("signals", "expected 'file' (P(t) from transformer_kw and the house loads) or 'openadr3', got '" + signals + "'");
  n.RejectUnknownKeys();
  std::string error;
  if (!c->supply.IsValid(&error)) n.Fail("", error);
}

void ReadSessionsSection(const ConfigNode& n, FleetConfig* c) {
  SessionSamplingOptions& s = c->sampling;
  const int64_t days = n.Int("days", s.days), arrivals = n.Int("arrivals_per_day", s.arrivals_per_day);
  if (days < 1) n.Fail("days", "expected an integer >= 1");
  if (arrivals < 1) n.Fail("arrivals_per_day", "expected an integer >= 1");
  n.RequireAtMost("days", static_cast<double>(days), limits::kMaxSamplingDays, "days");
  n.RequireAtMost("arrivals_per_day", static_cast<double>(arrivals), limits::kMaxArrivalsPerDay, "");
  s.days = static_cast<int>(days);
  s.charger_kind = n.String("charger_kind", s.charger_kind);
  s.arrivals_per_day = static_cast<int>(arrivals);
  if (!ParseStayModel(n.String("stay_model", ToString(s.stay_model)), &s.stay_model))
    n.Fail("stay_model", "expected time_of_stay_given_arrival_hour or connection_time");
  s.seed = static_cast<uint64_t>(n.Int("seed", static_cast<int64_t>(s.seed)));
  n.RejectUnknownKeys();
  std::string error;
  if (!s.IsValid(&error)) n.Fail("", error);
}

// openadr: is read with grid.signals: openadr3 and refused without it; so is a station on the
// grid_signal tariff.
void ReadSignalSections(const ConfigNode& root, FleetConfig* c) {
  const bool openadr = c->signals == SignalSource::kOpenAdr3;
  if (openadr != root.Has("openadr"))
    root.Fail("openadr", openadr ? "required with grid.signals: openadr3" : "only read with grid.signals: openadr3");
  for (const StationSpec& s : c->station_specs)
    if (s.tariff == kGridSignalTariff && !openadr)
      root.Child("station").Fail("tariff", "grid_signal needs grid.signals: openadr3");
  if (!openadr) return;
  const ConfigNode n = root.Child("openadr");
  ReadOpenAdrSection(n, &c->openadr);
  const std::string& fallback = c->openadr.fallback_tariff;
  if (fallback != kDayAheadTariff && !c->data.tariffs.count(fallback))
    n.Fail("fallback_tariff", "expected nl_day_ahead or a tariff of data.tariffs, got '" + fallback + "'");
}

RunSpec ReadRun(const ConfigNode& n, const DynamicsOptions& defaults) {
  RunSpec run;
  run.dynamics = ReadDynamics(n, defaults);
  run.label = n.String("label", fmt::format("{}/{}", ToString(run.dynamics.kind), ToString(run.dynamics.mode)));
  n.RejectUnknownKeys();
  return run;
}

void ReadSimOnlySections(const ConfigNode& root, FleetConfig* c) {
  if (root.Has("runs"))
    for (const ConfigNode& item : root.Items("runs")) c->runs.push_back(ReadRun(item, c->dynamics));
  if (root.Has("output")) {
    const ConfigNode out = root.Child("output");
    c->output.record_every = static_cast<int>(out.Int("record_every", c->output.record_every));
    c->output.states_max_agents = static_cast<int>(out.Int("states_max_agents", c->output.states_max_agents));
    if (c->output.record_every < 1) out.Fail("record_every", "expected an integer >= 1");
    out.RejectUnknownKeys();
  }
  if (root.Has("ipopt")) {
    const ConfigNode ip = root.Child("ipopt");
    c->ipopt_tolerance = ip.Double("tolerance", c->ipopt_tolerance);
    if (!(c->ipopt_tolerance > 0)) ip.Fail("tolerance", "expected a number > 0");
    ip.RejectUnknownKeys();
  }
}

void ReadLcmSection(const ConfigNode& lcm, FleetConfig* c) {
  c->lcm.url = lcm.String("url", c->lcm.url);
  c->lcm.channel_prefix = lcm.String("channel_prefix", c->lcm.channel_prefix);
  c->lcm.agent_groups = lcm.Bool("agent_groups", c->lcm.agent_groups);
  lcm.RejectUnknownKeys();
}

void ReadSecuritySection(const ConfigNode& sec, FleetConfig* c) {
  const std::string auth = sec.String("auth", c->security.auth_required ? "required" : "off");
  if (auth != "required" && auth != "off") sec.Fail("auth", "required or off");
  c->security.auth_required = auth == "required";
  c->security.key_dir = sec.String("key_dir", c->security.key_dir);
  c->security.max_clock_skew_s = sec.Double("max_clock_skew_s", c->security.max_clock_skew_s);
  if (!(c->security.max_clock_skew_s > 0.0 && c->security.max_clock_skew_s <= 3600.0))
    sec.Fail("max_clock_skew_s", "a number of seconds in (0, 3600]");
  sec.RejectUnknownKeys();
}

}  // namespace

const char* ToString(ArrivalInfo info) {
  switch (info) {
    case ArrivalInfo::kKnown: return "known";
    case ArrivalInfo::kForecast: return "forecast";
    case ArrivalInfo::kPluggedIn: break;
  }
  return "plugged_in";
}

uint64_t Fnv1a64(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

FleetConfig LoadFleetConfig(const std::string& file, const std::vector<std::string>& overrides) {
  const std::string text = ReadInputFile(file);
  return ReadFleetConfig(ConfigNode::Parse(text, file, overrides), file);
}

FleetConfig ReadFleetConfig(const ConfigNode& root, const std::string& file) {
  FleetConfig c;
  c.config_file = file;
  c.config_hash = Fnv1a64(ReadInputFile(file));
  const fs::path base = fs::path(file).parent_path();
  ReadFleetSection(root.Child("fleet"), base, &c);
  if (root.Has("data")) ReadDataSection(root.Child("data"), base, &c.data);
  else c.data.dir = Resolve(base, c.data.dir);
  // Without a station: section every station takes the defaults.
  ReadStationSection(root.Has("station") ? root.Child("station")
                                         : ConfigNode::Parse("station: {}", file, {}).Child("station"),
                     &c);
  if (root.Has("grid")) ReadGridSection(root.Child("grid"), &c);
  ReadSignalSections(root, &c);
  c.sampling.seed = DefaultSeed(c.seed, SeedStream::kSampling);
  if (root.Has("sessions")) ReadSessionsSection(root.Child("sessions"), &c);

  c.graph.nodes = c.stations;
  c.graph.seed = DefaultSeed(c.seed, SeedStream::kGraph);
  if (root.Has("network")) {
    const ConfigNode net = root.Child("network");
    c.hub_weight = net.Double("hub_weight", c.hub_weight);  // read first: ReadNetwork rejects unknown keys
    if (!(c.hub_weight > 0)) net.Fail("hub_weight", "expected a weight > 0 (the grid agent must reach every station)");
    ReadNetwork(net, c.seed, &c.graph, &c.schedule);
    std::string error;
    if (!c.graph.IsValid(&error)) net.Fail("", error);
  }
  c.noise.seed = DefaultSeed(c.seed, SeedStream::kNoise);
  if (root.Has("noise")) c.noise = ReadNoise(root.Child("noise"), c.seed);
  if (root.Has("dynamics")) {
    const RunSpec run = ReadRun(root.Child("dynamics"), DynamicsOptions{});
    c.dynamics = run.dynamics;
    c.dynamics_label = run.label;
  } else {
    c.dynamics_label = fmt::format("{}/{}", ToString(c.dynamics.kind), ToString(c.dynamics.mode));
  }
  if (root.Has("termination")) c.termination = ReadTermination(root.Child("termination"));
  ReadSimOnlySections(root, &c);
  if (root.Has("lcm")) ReadLcmSection(root.Child("lcm"), &c);
  if (root.Has("security")) ReadSecuritySection(root.Child("security"), &c);
  if (root.Has("chargers")) ReadChargersSection(root.Child("chargers"), &c);
  root.RejectUnknownKeys();
  std::string error;
  if (!c.IsValid(&error)) root.Fail("", error);
  RequireInputFile(root.Child("fleet"), "sessions_file", base);
  return c;
}

}  // namespace pevsched
