#include "charging/horizon/fleet_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <fmt/format.h>

#include "core/graph/generators.hpp"
#include "config/seeds.hpp"
#include "charging/forecast/arrival_forecast.hpp"
#include "charging/state/charging.hpp"
#include "charging/scenario/grid_power.hpp"
#include "charging/scenario/tariff.hpp"

namespace pevsched {
namespace {

bool Fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

// The station's cost over the horizon and its row of the activity mask: one firm target per
// session it knows of, over that session's plugged-in slots, with that EV's power limit.
PevStationCost StationCost(const FleetConfig& config, const FleetData& data, const StationSpec& spec,
                           const std::vector<Session>& sessions, const std::vector<int>& in_horizon,
                           const FleetState& state, int64_t k, unsigned char* active) {
  const int T = config.slots;
  PevStationCost c;
  c.price_per_kwh.resize(T);
  for (int t = 0; t < T; ++t) c.price_per_kwh[t] = PricePerKwh(data, spec.tariff, config.clock, k + t);
  c.slot_h = kSlotHours;
  c.gamma = spec.gamma;
  c.eta = spec.eta;
  c.energy_weight = spec.energy_weight;
  c.penalty = config.station_penalty;
  for (int index : in_horizon) {
    const Session& s = sessions[index];
    EnergyTarget target;
    target.from_slot = static_cast<int>(std::max<int64_t>(s.arrival_slot - k, 0));
    target.to_slot = static_cast<int>(std::min<int64_t>(s.departure_slot - k, T));
    const double delivered = state.delivered_kwh.empty() ? 0.0 : state.delivered_kwh[index];
    target.energy_kwh = std::max(s.energy_kwh - delivered, 0.0);
    target.p_max_kw = SessionPowerLimitKw(s, spec);
    target.value_per_kwh = SessionValuePerKwh(spec, target.to_slot, T);
    for (int t = target.from_slot; t < target.to_slot; ++t) active[t] = 1;
    c.targets.push_back(target);
  }
  return c;
}

// fleet.arrivals: forecast. The load the site's statistics expect from EVs not yet seen
// (forecast/arrival_forecast.hpp, from sessions that arrived by k only) is kept free of the
// cap, in part, and prices the slots it congests. Slot 0 is never touched: nothing unseen can
// draw in it, so the committed slot's cap stays P(k).
void ApplyForecastHedge(const FleetConfig& config, const FleetData& data, const std::vector<Session>& sessions,
                        int64_t k, Problem* p) {
  const ArrivalForecastInputs in{&data, &config.sampling, &config.station_specs, config.clock};
  const std::vector<double> forecast = ForecastUnseenLoadKw(in, sessions, k, p->slots);
  const ForecastHedge& hedge = config.forecast;
  for (int t = 1; t < p->slots; ++t) {
    const double adder = hedge.congestion_eur_per_kwh * ForecastCongestion(forecast[t], p->b[t]);
    p->b[t] -= hedge.reserve_share * forecast[t];
    for (int i = 0; i < config.stations; ++i) std::get<PevStationCost>(p->costs[i]).price_per_kwh[t] += adder;
  }
}

}  // namespace

std::vector<int> SessionsInHorizon(const std::vector<Session>& sessions, int station, int64_t k, int slots,
                                   ArrivalInfo arrivals) {
  std::vector<int> out;
  for (size_t s = 0; s < sessions.size(); ++s) {
    const Session& session = sessions[s];
    if (session.station != station || session.departure_slot <= k || session.arrival_slot >= k + slots) continue;
    if (arrivals != ArrivalInfo::kKnown && session.arrival_slot > k) continue;  // not here yet
    out.push_back(static_cast<int>(s));
  }
  std::stable_sort(out.begin(), out.end(),
                   [&](int a, int b) { return sessions[a].arrival_slot < sessions[b].arrival_slot; });
  return out;
}

namespace {

// What the builder cannot start from, named.
bool CheckFleetInputs(const FleetConfig& config, const FleetData& data, const std::vector<Session>& sessions,
                      const FleetState& state, std::string* error) {
  if (!config.IsValid(error)) return false;
  const int n = config.stations;
  if (!state.reserved_kw.empty() && state.reserved_kw.size() != static_cast<size_t>(n))
    return Fail(error, fmt::format("fleet state has {} reserves for {} stations", state.reserved_kw.size(), n));
  for (double r : state.reserved_kw)
    if (!(r >= 0.0 && std::isfinite(r))) return Fail(error, "a reserved power is negative or not finite");
  if (!state.delivered_kwh.empty() && state.delivered_kwh.size() != sessions.size())
    return Fail(error, fmt::format("fleet state has {} delivered energies for {} sessions",
                                   state.delivered_kwh.size(), sessions.size()));
  for (const Session& s : sessions)
    if (s.station < 0 || s.station >= n) return Fail(error, fmt::format("a session names station {} of {}", s.station, n));
  for (const StationSpec& spec : config.station_specs)
    if (!data.HasTariff(spec.tariff)) return Fail(error, "no data for tariff '" + spec.tariff + "'");
  if (config.supply.households > 0 && data.house_loads.houses.empty()) return Fail(error, "no house loads");
  if (data.day_ahead.index.empty()) return Fail(error, "no day-ahead prices");
  return true;
}

// What station i may draw outside the plan (FleetState::reserved_kw).
double Reserved(const FleetState& state, int i) {
  return static_cast<size_t>(i) < state.reserved_kw.size() ? state.reserved_kw[i] : 0.0;
}

// b = P(t) over the horizon, and the record of where P(t) and the grid price came from.
void SetSupply(const FleetConfig& config, const FleetData& data, int64_t k, FleetHorizon* out) {
  const int T = config.slots;
  Problem& p = out->problem;
  p.b.resize(T);
  const std::vector<double> supply = SupplyKw(config.supply, data, config.clock, k, T);
  for (int t = 0; t < T; ++t) p.b[t] = supply[t];
  if (!data.grid_signal.enabled) return;
  const SlotSignal signal = SignalOnSlots(data.grid_signal, config.clock, k, T);
  out->signal_stale = signal.stale;
  for (int t = 0; t < T; ++t) out->cap_source.push_back(CapSourceName(signal.cap_source[t]));
  out->cap_event = signal.cap_event;
  out->price_event = signal.price_event;
  out->signal_cap_kw = signal.cap_kw;
  out->signal_price = signal.price_per_kwh;
}

// The n station costs (with their masks and the sessions they stand for), then the grid agent's.
bool SetCosts(const FleetConfig& config, const FleetData& data, const std::vector<Session>& sessions,
              const FleetState& state, int64_t k, FleetHorizon* out, std::string* error) {
  const int n = config.stations, T = config.slots;
  Problem& p = out->problem;
  p.active.assign(static_cast<size_t>(n + 1) * T, 0);
  out->session_of_station.assign(n, -1);
  out->target_sessions.assign(n, {});
  for (int i = 0; i < n; ++i) {
    const std::vector<int> in_horizon =
        Reserved(state, i) > 0.0 ? std::vector<int>{} : SessionsInHorizon(sessions, i, k, T, config.arrivals);
    p.costs.push_back(StationCost(config, data, config.station_specs[i], sessions, in_horizon, state, k,
                                  p.active.data() + static_cast<size_t>(i) * T));
    out->target_sessions[i] = in_horizon;
    out->session_of_station[i] = SessionPluggedAt(sessions, i, k);  // the one definition, charging/state
  }
  if (config.arrivals == ArrivalInfo::kForecast) ApplyForecastHedge(config, data, sessions, k, &p);
  double reserved = 0.0;
  for (int i = 0; i < n; ++i) reserved += Reserved(state, i);
  for (int t = 0; t < T; ++t) p.b[t] = std::max(p.b[t] - reserved, 0.0);
  GridAgentCost grid = config.grid;
  grid.SetCapFloor(p.b);
  p.costs.push_back(grid);
  std::fill(p.active.begin() + static_cast<ptrdiff_t>(n) * T, p.active.end(), 1);
  for (int i = 0; i < n; ++i) {
    const auto& price = std::get<PevStationCost>(p.costs[i]).price_per_kwh;
    if (!price.allFinite()) return Fail(error, fmt::format("station {}: tariff gives no price in the horizon", i));
  }
  return p.IsValid(error);
}

// x0: each station's row of the last plan committed before k, shifted to k and zero where it
// takes no part (warm start), or x = 0; the grid agent holds the rest, s = P - sum x, so the
// start balances exactly whatever the plans were. Returns false only on a malformed state.
bool SetWarmStart(const FleetConfig& config, const FleetState& state, int64_t k, FleetHorizon* out,
                  std::string* error) {
  const int n = config.stations, T = config.slots;
  const Problem& p = out->problem;
  out->x0 = AgentMatrix::Zero(n + 1, T);
  if (!config.warm_start || state.plan_before.empty()) return true;
  if (state.plan_before.size() != static_cast<size_t>(n))
    return Fail(error, fmt::format("fleet state has {} plan rows for {} stations", state.plan_before.size(), n));
  for (int i = 0; i < n; ++i) {
    out->warm_started |= state.plan_before[i].horizon >= 0;
    for (int t = 0; t < T; ++t)
      if (p.IsActive(i, t)) out->x0(i, t) = state.plan_before[i].PowerAt(k + t);
  }
  return true;
}

// A session no plan provided for (a cold start, or an EV that arrived since) starts spread
// evenly over its window at the power that would fill it, within its EV's limit: the
// dynamics then only have to move energy along the prices and the cap, instead of carrying
// all of it from the grid agent one sign step at a time. Returns whether such a session with
// energy to receive exists (the warm start knows nothing of it).
bool FillNewSessions(const FleetConfig& config, FleetHorizon* out) {
  bool new_session = false;
  const Problem& p = out->problem;
  for (int i = 0; config.fill_start && i < config.stations; ++i) {
    const auto& cost = std::get<PevStationCost>(p.costs[i]);
    for (const EnergyTarget& target : cost.targets) {
      int slots = 0;
      double planned = 0.0;
      for (int t = target.from_slot; t < target.to_slot; ++t)
        if (p.IsActive(i, t)) ++slots, planned += out->x0(i, t);
      if (slots == 0 || planned > 0.0) continue;
      new_session = new_session || target.energy_kwh > 0.0;
      const double fill = std::min(target.p_max_kw, target.energy_kwh / (cost.eta * cost.slot_h * slots));
      for (int t = target.from_slot; t < target.to_slot; ++t)
        if (p.IsActive(i, t)) out->x0(i, t) = fill;
    }
  }
  return new_session;
}

bool NoStationActive(const Problem& p, int stations) {
  for (int i = 0; i < stations; ++i)
    for (int t = 0; t < p.slots; ++t)
      if (p.IsActive(i, t)) return false;
  return true;
}

// The graph with the grid hub, the noise, the dynamics and the termination of horizon k.
bool SetNetworkAndRules(const FleetConfig& config, int64_t k, bool new_session, FleetHorizon* out,
                        std::string* error) {
  GraphOptions graph = config.graph;
  graph.nodes = config.stations;
  if (!MakeGraph(graph, &out->graph, error)) return false;
  AddHub(&out->graph, config.hub_weight);
  out->schedule = EdgeSchedule(out->graph, config.schedule);
  out->noise = config.noise;
  out->noise.seed = HorizonNoiseSeed(config.noise.seed, k);
  out->dynamics = config.dynamics;
  out->termination = config.termination;
  // A warm start is usually within the noise floor of the optimum already: a shorter budget
  // only has to absorb what changed (an arrival, a new slot at the end).
  // An EV that arrived since that plan has to find its place: it gets arrival_max_iterations.
  if (out->warm_started && config.warm_max_iterations > 0) {
    const int64_t budget = new_session && config.arrival_max_iterations > 0 ? config.arrival_max_iterations
                                                                             : config.warm_max_iterations;
    out->termination.max_iterations = std::min(out->termination.max_iterations, budget);
  }
  // fleet.idle_stop: no station takes part in any slot (nothing plugged in or known), so every
  // x stays 0 and s = P whatever the dynamics do: one iteration, not a budget's worth.
  if (config.idle_stop && NoStationActive(out->problem, config.stations)) out->termination.max_iterations = 1;
  return true;
}

}  // namespace

bool BuildFleetHorizon(const FleetConfig& config, const FleetData& data, const std::vector<Session>& sessions,
                       const FleetState& state, int64_t k, FleetHorizon* h, std::string* error) {
  if (!CheckFleetInputs(config, data, sessions, state, error)) return false;
  const int n = config.stations;
  FleetHorizon out;
  out.fleet_id = config.fleet_id;
  out.horizon_id = k;
  out.stations = n;
  out.problem.slots = config.slots;
  out.problem.a = Eigen::VectorXd::Ones(n + 1);
  SetSupply(config, data, k, &out);
  if (!SetCosts(config, data, sessions, state, k, &out, error)) return false;
  if (!SetWarmStart(config, state, k, &out, error)) return false;
  const bool new_session = FillNewSessions(config, &out);
  for (int t = 0; t < config.slots; ++t) out.x0(n, t) = out.problem.b[t] - out.x0.col(t).head(n).sum();
  if (!SetNetworkAndRules(config, k, new_session, &out, error)) return false;
  out.seed = HorizonSeed(config.seed, k);
  out.config_hash = config.config_hash;
  *h = std::move(out);
  return true;
}

nlohmann::json HorizonSignalJson(const FleetHorizon& h) {
  return {{"stale", h.signal_stale}, {"cap_source", h.cap_source}, {"cap_event", h.cap_event},
          {"price_event", h.price_event}};
}

FleetHorizon BuildFleetHorizon(const FleetConfig& config, const FleetData& data, const std::vector<Session>& sessions,
                               const FleetState& state, int64_t k) {
  FleetHorizon h;
  std::string error;
  if (!BuildFleetHorizon(config, data, sessions, state, k, &h, &error))
    throw std::invalid_argument("BuildFleetHorizon: " + error);
  return h;
}

}  // namespace pevsched
