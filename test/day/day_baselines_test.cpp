// The day library on a short real-data day (8 stations, sampled sessions, T = 16): the offline
// optimum bounds every schedule's day cost from below, the uncontrolled baseline delivers what
// the charger physics allows (computed here by hand), and every schedule balances the day
// problem's coupling by construction.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "day/baselines.hpp"
#include "day/day_kpis.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/pev_test_util.hpp"

namespace pevsched {
namespace {

constexpr int64_t kFrom = 68, kTo = 83;  // 17:00 to 21:00: evening arrivals

FleetInputs ShortDay() {
  return LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(),
                                         {"fleet.stations=8", "fleet.sessions_file=\"\"", "fleet.slots=16"}));
}

IpoptOptions Tight() {
  IpoptOptions o;
  o.tolerance = 1e-9;
  return o;
}

TEST(DayProblem, HasOneAgentPerSessionOfTheDayAndTheGridAgent) {
  const FleetInputs in = ShortDay();
  const DayProblem day = BuildDayProblem(in, kFrom, kTo);
  int expected = 0;
  for (const Session& s : in.sessions) expected += (s.departure_slot > kFrom && s.arrival_slot <= kTo) ? 1 : 0;
  ASSERT_GT(expected, 0) << "the sampled day has no session in the window; pick another window";
  EXPECT_EQ(static_cast<int>(day.session_of_agent.size()), expected);
  EXPECT_EQ(day.problem.agents(), expected + 1);
  std::string error;
  EXPECT_TRUE(day.problem.IsValid(&error)) << error;
}

TEST(DayBaselines, OfflineOptimumIsALowerBoundOfEveryScheduleAndOfItsOwnAppliedPlan) {
  const FleetInputs in = ShortDay();
  const DayProblem day = BuildDayProblem(in, kFrom, kTo);
  const OfflineRun offline = RunOffline(in, day, Tight());
  ASSERT_TRUE(offline.solution.ok()) << offline.solution.BriefReport();
  const double f_star = offline.solution.f_star;
  const double tol = 1e-6 * std::max(1.0, std::fabs(f_star));
  const DaySchedule uncontrolled = RunUncontrolled(in, kFrom, kTo);
  const CentralisedMpcRun mpc = RunCentralisedMpc(in, kFrom, kTo, Tight());
  EXPECT_EQ(mpc.horizons, kTo - kFrom + 1);
  EXPECT_EQ(mpc.horizons_failed, 0);
  const DaySchedule nothing(kFrom, static_cast<int>(kTo - kFrom + 1), in.config.stations);
  for (const DaySchedule* s : {&uncontrolled, &mpc.schedule, &offline.schedule, &nothing})
    EXPECT_GE(ComputeDayKpis(in, day, *s).day_cost_eur, f_star - tol);
  // Charging nothing at all must be strictly worse than the optimum on a day with demand.
  EXPECT_GT(ComputeDayKpis(in, day, nothing).day_cost_eur, f_star + tol);
}

TEST(DayBaselines, UncontrolledDeliversWhatTheChargerAllowsFromArrival) {
  const FleetInputs in = ShortDay();
  const DayProblem day = BuildDayProblem(in, kFrom, kTo);
  const DayKpis k = ComputeDayKpis(in, day, RunUncontrolled(in, kFrom, kTo));
  for (int j : day.session_of_agent) {
    const Session& s = in.sessions[j];
    const StationSpec& spec = in.config.station_specs[s.station];
    const int64_t slots = std::min(s.departure_slot, kTo + 1) - std::max(s.arrival_slot, kFrom);
    const double most = spec.eta * 0.25 * std::min(spec.p_max_kw, s.max_power_kw) * static_cast<double>(slots);
    EXPECT_NEAR(k.delivered_by_session[j], std::min(s.energy_kwh, most), 1e-9) << "session " << j;
  }
  EXPECT_NEAR(k.energy_delivered_kwh + k.unmet_energy_kwh, k.energy_requested_kwh, 1e-9);
}

TEST(DayBaselines, ScheduleAsAgentsBalancesTheCouplingExactly) {
  const FleetInputs in = ShortDay();
  const DayProblem day = BuildDayProblem(in, kFrom, kTo);
  const AgentMatrix x = DayScheduleAsAgents(day, RunUncontrolled(in, kFrom, kTo));
  EXPECT_LE(BalanceErrorAbs(day.problem, x), 1e-9);
  // Each session's power sits only in slots where it is plugged in.
  for (size_t a = 0; a < day.session_of_agent.size(); ++a)
    for (int t = 0; t < day.problem.slots; ++t)
      if (!day.problem.IsActive(static_cast<int>(a), t)) {
        EXPECT_EQ(x(static_cast<int>(a), t), 0.0);
      }
}

TEST(DayBaselines, CentralisedMpcNeverChargesAboveTheLimitOrOutsideTheStay) {
  const FleetInputs in = ShortDay();
  const DaySchedule s = RunCentralisedMpc(in, kFrom, kTo, Tight()).schedule;
  for (int i = 0; i < s.stations; ++i)
    for (int t = 0; t < s.slots; ++t) {
      const int j = s.session(i, t);
      if (j < 0) {
        EXPECT_EQ(s.power_kw(i, t), 0.0);
        continue;
      }
      const Session& e = in.sessions[j];
      EXPECT_LE(e.arrival_slot, kFrom + t);
      EXPECT_GT(e.departure_slot, kFrom + t);
      EXPECT_GE(s.power_kw(i, t), 0.0);
      EXPECT_LE(s.power_kw(i, t), std::min(in.config.station_specs[i].p_max_kw, e.max_power_kw) + 1e-12);
    }
}

// The offline day problem ranks its sessions by their own departure, as a horizon does: v_j =
// v*(1 + rho*(T - to_j)/T) with to_j the session's departure in the day (it once read to_slot
// before setting it, so every session got the top value v*(1 + rho)).
TEST(DayProblem, SessionValuesFollowTheirOwnDeparture) {
  const FleetInputs in = ShortDay();
  const DayProblem day = BuildDayProblem(in, kFrom, kTo);
  const int T = day.problem.slots;
  std::vector<double> values;
  for (size_t a = 0; a < day.session_of_agent.size(); ++a) {
    const Session& s = in.sessions[day.session_of_agent[a]];
    const StationSpec& spec = in.config.station_specs[s.station];
    const EnergyTarget& target = std::get<PevStationCost>(day.problem.costs[a]).targets.front();
    const double to = static_cast<double>(std::min<int64_t>(s.departure_slot, kTo + 1) - kFrom);
    EXPECT_DOUBLE_EQ(target.value_per_kwh, spec.unserved_eur_per_kwh * (1.0 + spec.departure_priority * (T - to) / T));
    values.push_back(target.value_per_kwh);
  }
  EXPECT_GT(*std::max_element(values.begin(), values.end()), *std::min_element(values.begin(), values.end()))
      << "the window should hold sessions that leave at different times";
}

// A ranking window is measured from a horizon's "now"; the offline day problem has none, so it
// ranks over the whole day as without one (from its first slot, a window of 4 would have
// given every session leaving after kFrom + 4 the bare v, and most of them do).
TEST(DayProblem, RanksOverTheWholeDayWhateverTheWindow) {
  const FleetInputs in = LoadFleetInputs(LoadFleetConfig(
      testing::FleetYaml(), {"fleet.stations=8", "fleet.sessions_file=\"\"", "fleet.slots=16",
                             "station.departure_priority_slots=4"}));
  ASSERT_EQ(in.config.station_specs.front().departure_priority_slots, 4);
  const DayProblem day = BuildDayProblem(in, kFrom, kTo);
  const int T = day.problem.slots;
  int after_window = 0;
  for (size_t a = 0; a < day.session_of_agent.size(); ++a) {
    const Session& s = in.sessions[day.session_of_agent[a]];
    const StationSpec& spec = in.config.station_specs[s.station];
    const double to = static_cast<double>(std::min<int64_t>(s.departure_slot, kTo + 1) - kFrom);
    EXPECT_DOUBLE_EQ(std::get<PevStationCost>(day.problem.costs[a]).targets.front().value_per_kwh,
                     spec.unserved_eur_per_kwh * (1.0 + spec.departure_priority * (T - to) / T));
    after_window += to > 4 && to < T;
  }
  EXPECT_GT(after_window, 0) << "some session should leave after the window but before the day's end";
}

// With the default exact cap, neither the offline optimum nor the centralised MPC draws more than
// P(t) in any slot (the reference obeys the cap it judges; the uncontrolled baseline is blind
// to P by definition).
TEST(DayBaselines, OfflineAndMpcNeverExceedTheCap) {
  const FleetInputs in = LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), {"fleet.stations=8",
      "fleet.sessions_file=\"\"", "fleet.slots=16", "grid.transformer_kw=110"}));
  ASSERT_TRUE(in.config.grid.exact_cap);
  const DayProblem day = BuildDayProblem(in, kFrom, kTo);
  const OfflineRun offline = RunOffline(in, day, Tight());
  ASSERT_TRUE(offline.solution.ok()) << offline.solution.BriefReport();
  const CentralisedMpcRun mpc = RunCentralisedMpc(in, kFrom, kTo, Tight());
  const DaySchedule uncontrolled = RunUncontrolled(in, kFrom, kTo);
  double binding = 0.0;
  for (int t = 0; t < day.problem.slots; ++t) {
    const double cap = std::max(day.problem.b[t], 0.0);
    EXPECT_LE(offline.schedule.FleetPowerKw(t), cap + 1e-6) << "slot " << kFrom + t;
    EXPECT_LE(mpc.schedule.FleetPowerKw(t), cap + 1e-6) << "slot " << kFrom + t;
    binding = std::max(binding, uncontrolled.FleetPowerKw(t) - cap);
  }
  EXPECT_GT(binding, 1.0) << "the feeder should bind on this day, or the test shows nothing";
}

// fleet.arrivals: forecast plans each horizon against a cap lowered by the reserve and prices
// raised by the forecast congestion after slot k, but what the MPC commits still keeps P(t).
TEST(DayBaselines, MpcWithTheForecastNeverExceedsTheCap) {
  const FleetInputs in = LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), {"fleet.stations=8",
      "fleet.sessions_file=\"\"", "fleet.slots=16", "grid.transformer_kw=110", "fleet.arrivals=forecast",
      "fleet.forecast_reserve_share=1", "fleet.forecast_congestion_eur_per_kwh=0.2"}));
  const DayProblem day = BuildDayProblem(in, kFrom, kTo);
  const CentralisedMpcRun mpc = RunCentralisedMpc(in, kFrom, kTo, Tight());
  EXPECT_EQ(mpc.horizons_failed, 0);
  double busiest = 0.0;  // the MPC does fill the feeder in some slot, or the test shows nothing
  for (int t = 0; t < day.problem.slots; ++t) {
    const double cap = std::max(day.problem.b[t], 0.0);
    EXPECT_LE(mpc.schedule.FleetPowerKw(t), cap + 1e-6) << "slot " << kFrom + t;
    busiest = std::max(busiest, mpc.schedule.FleetPowerKw(t) - cap);
  }
  EXPECT_GT(busiest, -1.0);
}

}  // namespace
}  // namespace pevsched
