// fleet.arrivals: forecast on the shipped default fleet (docs/day.md "Forecast arrivals"): a
// horizon at k uses nothing that arrives after k, and the forecast it hedges with agrees with
// the site's own sampler.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "charging/forecast/arrival_forecast.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/horizon/fleet_builder.hpp"
#include "charging/scenario/session_sampler.hpp"
#include "charging/state/charging.hpp"
#include "support/paths.hpp"

namespace pevsched {
namespace {

constexpr int64_t kEvening = 64;  // 16:00, before the evening's arrivals

const FleetInputs& Inputs(const std::string& arrivals) {
  static const FleetInputs forecast = LoadFleetInputs(LoadFleetConfig(
      testing::FleetYaml(),
      {"fleet.arrivals=forecast", "fleet.forecast_reserve_share=0.5", "fleet.forecast_congestion_eur_per_kwh=0.2"}));
  static const FleetInputs known = [] {
    FleetInputs in = forecast;
    in.config.arrivals = ArrivalInfo::kKnown;
    return in;
  }();
  static const FleetInputs plugged = [] {
    FleetInputs in = forecast;
    in.config.arrivals = ArrivalInfo::kPluggedIn;
    return in;
  }();
  return arrivals == "forecast" ? forecast : arrivals == "known" ? known : plugged;
}

template <typename T>
void Append(std::string* bytes, const T* data, size_t count) {
  bytes->append(reinterpret_cast<const char*>(data), count * sizeof(T));
}

// Every number of the horizon's problem and start, as raw bytes: equal strings are bit-identical.
std::string ProblemBytes(const FleetHorizon& h) {
  const Problem& p = h.problem;
  std::string bytes;
  Append(&bytes, &p.slots, 1);
  Append(&bytes, p.a.data(), static_cast<size_t>(p.a.size()));
  Append(&bytes, p.b.data(), static_cast<size_t>(p.b.size()));
  Append(&bytes, p.active.data(), p.active.size());
  for (const AgentCost& cost : p.costs) {
    if (const auto* s = std::get_if<PevStationCost>(&cost)) {
      Append(&bytes, s->price_per_kwh.data(), static_cast<size_t>(s->price_per_kwh.size()));
      const double scalars[] = {s->slot_h, s->gamma, s->eta, s->energy_weight, s->penalty.weight};
      Append(&bytes, scalars, 5);
      for (const EnergyTarget& t : s->targets) {
        const double fields[] = {static_cast<double>(t.from_slot), static_cast<double>(t.to_slot), t.energy_kwh,
                                 t.p_max_kw, t.value_per_kwh, t.surplus_kwh};
        Append(&bytes, fields, 6);
      }
    } else if (const auto* g = std::get_if<GridAgentCost>(&cost)) {
      const double scalars[] = {g->quadratic, g->sigma_g, g->exact_cap ? 1.0 : 0.0};
      Append(&bytes, scalars, 3);
      Append(&bytes, g->cap_floor_kw.data(), g->cap_floor_kw.size());
    }
  }
  Append(&bytes, h.x0.data(), static_cast<size_t>(h.x0.size()));
  Append(&bytes, &h.termination.max_iterations, 1);
  return bytes;
}

// The scenario as it might have gone after k: every row that arrives after k moved, shortened,
// resized or dropped (within its own window, so a station's windows never overlap), and new EVs
// arriving after k at stations that are free at k and would otherwise see none.
std::vector<Session> RewriteTheFuture(const std::vector<Session>& sessions, int64_t k) {
  std::vector<Session> out;
  std::vector<bool> future(40, false);
  int changed = 0;
  for (const Session& s : sessions) {
    if (s.arrival_slot <= k) {
      out.push_back(s);
      continue;
    }
    future[s.station] = true;
    if (++changed % 3 == 0) continue;  // this EV never comes
    Session moved = s;
    moved.arrival_slot = std::min(s.arrival_slot + changed % 3, s.departure_slot - 1);
    moved.departure_slot = std::max(moved.arrival_slot + 1, s.departure_slot - changed % 4);
    moved.energy_kwh = 2.0 + 0.7 * (changed % 17);
    moved.max_power_kw = changed % 2 ? 3.7 : 11.0;
    out.push_back(moved);
  }
  for (int station = 0; station < 40; ++station) {
    if (future[station] || SessionPluggedAt(sessions, station, k) >= 0) continue;
    Session extra = sessions.front();
    extra.station = station;
    extra.arrival_slot = k + 1 + station % 7;
    extra.departure_slot = extra.arrival_slot + 20;
    extra.energy_kwh = 9.5;
    out.push_back(extra);
  }
  return out;
}

TEST(ForecastArrivals, RowsAfterKLeaveHorizonKsProblemBitIdentical) {
  for (int64_t k : {int64_t{0}, int64_t{40}, kEvening, int64_t{70}, int64_t{95}}) {
    const FleetInputs& in = Inputs("forecast");
    const std::vector<Session> other = RewriteTheFuture(in.sessions, k);
    const FleetHorizon h = BuildFleetHorizon(in.config, in.data, in.sessions, {}, k);
    const FleetHorizon h2 = BuildFleetHorizon(in.config, in.data, other, {}, k);
    EXPECT_EQ(ProblemBytes(h), ProblemBytes(h2)) << "horizon " << k << " saw a row that arrives after it";
    // The rewrite is one that matters: with reservations (`known`) the same horizon changes.
    const FleetInputs& known = Inputs("known");
    EXPECT_NE(ProblemBytes(BuildFleetHorizon(known.config, known.data, known.sessions, {}, k)),
              ProblemBytes(BuildFleetHorizon(known.config, known.data, other, {}, k)))
        << "horizon " << k;
  }
}

TEST(ForecastArrivals, HedgesOnlyTheSlotsAfterK) {
  const FleetInputs& f = Inputs("forecast");
  const FleetInputs& p = Inputs("plugged_in");
  const FleetHorizon hedged = BuildFleetHorizon(f.config, f.data, f.sessions, {}, kEvening);
  const FleetHorizon plain = BuildFleetHorizon(p.config, p.data, p.sessions, {}, kEvening);
  EXPECT_EQ(hedged.problem.b[0], plain.problem.b[0]) << "the committed slot keeps the whole cap P(k)";
  EXPECT_EQ(hedged.problem.active, plain.problem.active) << "the same EVs are known";
  int lower = 0, dearer = 0;
  for (int t = 1; t < hedged.problem.slots; ++t) {
    EXPECT_LE(hedged.problem.b[t], plain.problem.b[t]) << "slot " << t;
    lower += hedged.problem.b[t] < plain.problem.b[t];
    const double a = std::get<PevStationCost>(hedged.problem.costs[0]).price_per_kwh[t];
    const double b = std::get<PevStationCost>(plain.problem.costs[0]).price_per_kwh[t];
    EXPECT_GE(a, b) << "slot " << t;
    dearer += a > b;
  }
  EXPECT_GT(lower, 8) << "the evening's arrivals are forecast";
  EXPECT_GT(dearer, 8);
}


// The forecast against the site's own sampler: over 400 drawn two-day scenarios, the first EV
// that arrives after k at each station free at k, charged as fast as it can from arrival (at
// its sampled energy and EV limit), averaged per free station. The forecast takes the means of
// the distributions instead (and neither the battery nor the stay caps the energy), so it may
// sit a little above; the test bounds the whole evening's energy and each slot's load.
TEST(ForecastArrivals, AgreesWithTheSamplersFirstArrivalsAfterK) {
  const FleetInputs& in = Inputs("forecast");
  const FleetConfig& c = in.config;
  const int T = c.slots;
  const ArrivalForecastInputs site{&in.data, &c.sampling, &c.station_specs, c.clock};
  const std::vector<double> forecast = ForecastUnseenLoadKw(site, {}, kEvening, T);  // every station free
  std::vector<double> sampled(T, 0.0);
  int free_stations = 0;
  for (uint64_t seed = 1; seed <= 400; ++seed) {
    SessionSamplingOptions o = c.sampling;
    o.seed = seed;
    o.days = 2;
    const std::vector<Session> drawn = SampleSessions(o, in.data, c.station_specs, c.clock);
    for (int i = 0; i < c.stations; ++i) {
      if (SessionPluggedAt(drawn, i, kEvening) >= 0) continue;
      ++free_stations;
      const Session* first = nullptr;
      for (const Session& s : drawn)
        if (s.station == i && s.arrival_slot > kEvening && s.arrival_slot < kEvening + T &&
            (!first || s.arrival_slot < first->arrival_slot))
          first = &s;
      if (!first) continue;
      const StationSpec& spec = c.station_specs[i];
      const double power = SessionPowerLimitKw(*first, spec);
      double left = first->energy_kwh;
      for (int64_t u = first->arrival_slot; u < kEvening + T && left > 0.0; ++u) {
        const double kw = std::min(power, left / (spec.eta * kSlotHours));
        sampled[u - kEvening] += kw;
        left -= kw * spec.eta * kSlotHours;
      }
    }
  }
  ASSERT_GT(free_stations, 1000);
  double forecast_kwh = 0.0, sampled_kwh = 0.0, peak = 0.0;
  for (int t = 0; t < T; ++t) {
    sampled[t] /= free_stations;
    forecast_kwh += forecast[t] / c.stations * kSlotHours;
    sampled_kwh += sampled[t] * kSlotHours;
    peak = std::max(peak, sampled[t]);
  }
  EXPECT_GT(sampled_kwh, 1.0) << "EVs do arrive after 16:00";
  EXPECT_NEAR(forecast_kwh / sampled_kwh, 1.0, 0.2) << forecast_kwh << " kWh forecast per station, " << sampled_kwh << " drawn";
  for (int t = 0; t < T; ++t)
    EXPECT_NEAR(forecast[t] / c.stations, sampled[t], 0.25 * peak) << "slot " << kEvening + t;
}

}  // namespace
}  // namespace pevsched
