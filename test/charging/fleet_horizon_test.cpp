// The horizon builder on the shipped default fleet: the activity mask recomputed from the
// sessions, the feasible start, the per-station cost data, the graph, determinism, and the
// centralised optimum's physical sanity (Ipopt).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "centralised/energy_kkt.hpp"
#include "centralised/ipopt_solver.hpp"
#include "charging/state/charging.hpp"
#include "charging/horizon/fleet_builder.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/scenario/grid_power.hpp"
#include "charging/scenario/tariff.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

const FleetInputs& Inputs() {
  static const FleetInputs inputs = LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), {}));
  return inputs;
}

FleetHorizon Build(int64_t k, const FleetState& state = {}) {
  const FleetInputs& in = Inputs();
  return BuildFleetHorizon(in.config, in.data, in.sessions, state, k);
}

bool PluggedAt(int station, int64_t slot) {
  for (const Session& s : Inputs().sessions)
    if (s.station == station && s.arrival_slot <= slot && slot < s.departure_slot) return true;
  return false;
}

TEST(HorizonBuilder, KnownArrivalsMaskExactlyThePluggedSlots) {
  const FleetInputs& in = Inputs();
  FleetConfig config = in.config;
  config.arrivals = ArrivalInfo::kKnown;
  for (int64_t k : {0, 40, 64, 95}) {
    const FleetHorizon h = BuildFleetHorizon(config, in.data, in.sessions, {}, k);
    const int n = h.stations, T = h.problem.slots;
    ASSERT_EQ(h.problem.agents(), n + 1);
    int active = 0;
    for (int i = 0; i < n; ++i)
      for (int t = 0; t < T; ++t) {
        EXPECT_EQ(h.problem.IsActive(i, t), PluggedAt(i, k + t)) << "k " << k << " station " << i << " slot " << t;
        active += h.problem.IsActive(i, t);
      }
    for (int t = 0; t < T; ++t) EXPECT_TRUE(h.problem.IsActive(n, t)) << "the grid agent takes part in every slot";
    EXPECT_GT(active, 0);
  }
}

TEST(HorizonBuilder, WarmStartsFromThePreviousPlanShiftedAndStillBalances) {
  const int64_t k = 64;
  const FleetHorizon cold = Build(k);
  const int n = cold.stations, T = cold.problem.slots;
  // Every station's row of a plan committed at k - 1 (distinct values per slot), one at k - 3.
  FleetState state;
  for (int i = 0; i < n; ++i) {
    PlanRow row;
    row.horizon = i % 2 ? k - 1 : k - 3;
    for (int t = 0; t < T; ++t) row.x_kw.push_back(1.0 + 0.01 * i + 0.001 * t);
    state.plan_before.push_back(row);
  }
  const FleetHorizon warm = Build(k, state);
  int shifted = 0;
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < T; ++t) {
      const int64_t src = k + t - state.plan_before[i].horizon;  // the plan's own slot index
      const double expected = !warm.problem.IsActive(i, t) || src >= T ? 0.0 : state.plan_before[i].x_kw[src];
      EXPECT_EQ(warm.x0(i, t), expected) << "station " << i << " slot " << t;
      shifted += expected != 0.0;
    }
  EXPECT_GT(shifted, 0);
  EXPECT_LE(BalanceErrorAbs(warm.problem, warm.x0), 1e-12);
  // The warm start changes x0 only: the problem is the cold one.
  EXPECT_EQ(warm.problem.b, cold.problem.b);
  EXPECT_EQ(warm.problem.active, cold.problem.active);
  // A warm-started horizon takes the warm budget when one is set.
  EXPECT_FALSE(cold.warm_started);
  EXPECT_TRUE(warm.warm_started);
  const FleetInputs budget = LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), {"fleet.warm_max_iterations=123"}));
  EXPECT_EQ(BuildFleetHorizon(budget.config, budget.data, budget.sessions, state, k).termination.max_iterations, 123);
  EXPECT_EQ(BuildFleetHorizon(budget.config, budget.data, budget.sessions, FleetState{}, k).termination.max_iterations,
            budget.config.termination.max_iterations);
  // fleet.warm_start = false ignores the plans.
  const FleetInputs off = LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), {"fleet.warm_start=false"}));
  EXPECT_EQ(BuildFleetHorizon(off.config, off.data, off.sessions, state, k).x0, cold.x0);
}

TEST(HorizonBuilder, StartsBalancedWithTheGridHoldingP) {
  const FleetInputs& in = Inputs();
  FleetConfig config = in.config;
  config.fill_start = false;
  const FleetHorizon h = BuildFleetHorizon(config, in.data, in.sessions, {}, 64);
  const int n = h.stations;
  EXPECT_EQ(BalanceErrorAbs(h.problem, h.x0), 0.0);
  for (int t = 0; t < h.problem.slots; ++t) {
    EXPECT_DOUBLE_EQ(h.problem.b[t], AvailablePowerKw(in.config.supply, in.data.house_loads, in.config.clock, 64 + t));
    EXPECT_EQ(h.x0(n, t), h.problem.b[t]);
    for (int i = 0; i < n; ++i) EXPECT_EQ(h.x0(i, t), 0.0);
  }
  EXPECT_EQ(h.problem.a, Eigen::VectorXd::Ones(n + 1));
  EXPECT_EQ(h.horizon_id, 64);
  EXPECT_EQ(h.config_hash, in.config.config_hash);
}

// Under `known` every session that overlaps the horizon is one firm target with its own
// window, remaining need, EV limit and value; computed here from the scenario rows.
TEST(HorizonBuilder, KnownArrivalsGiveOneTargetPerSession) {
  const FleetInputs& in = Inputs();
  FleetConfig config = in.config;
  config.arrivals = ArrivalInfo::kKnown;
  const int64_t k = 64;
  FleetState state;
  state.delivered_kwh.assign(in.sessions.size(), 0.0);
  for (size_t s = 0; s < in.sessions.size(); ++s) state.delivered_kwh[s] = 0.1 * static_cast<double>(s % 7);
  const FleetHorizon h = BuildFleetHorizon(config, in.data, in.sessions, state, k);
  const int T = config.slots;
  int stations_with_two = 0;
  for (int i = 0; i < h.stations; ++i) {
    std::vector<int> expected;
    for (size_t s = 0; s < in.sessions.size(); ++s)
      if (in.sessions[s].station == i && in.sessions[s].departure_slot > k && in.sessions[s].arrival_slot < k + T)
        expected.push_back(static_cast<int>(s));
    std::sort(expected.begin(), expected.end(),
              [&](int a, int b) { return in.sessions[a].arrival_slot < in.sessions[b].arrival_slot; });
    EXPECT_EQ(h.target_sessions[i], expected) << "station " << i;
    const auto& c = std::get<PevStationCost>(h.problem.costs[i]);
    ASSERT_EQ(c.targets.size(), expected.size());
    const StationSpec& spec = config.station_specs[i];
    for (size_t j = 0; j < expected.size(); ++j) {
      const Session& s = in.sessions[expected[j]];
      const EnergyTarget& target = c.targets[j];
      EXPECT_EQ(target.from_slot, std::max<int64_t>(s.arrival_slot - k, 0));
      EXPECT_EQ(target.to_slot, std::min<int64_t>(s.departure_slot - k, T));
      EXPECT_DOUBLE_EQ(target.energy_kwh, std::max(s.energy_kwh - state.delivered_kwh[expected[j]], 0.0));
      EXPECT_DOUBLE_EQ(target.p_max_kw, std::min(spec.p_max_kw, s.max_power_kw));
      // v_j = v*(1 + rho*(W - to_j)_+/W), W the ranking window (the horizon when 0).
      const int W = spec.departure_priority_slots > 0 ? spec.departure_priority_slots : T;
      const double sooner = std::max<double>(W - std::min<int64_t>(s.departure_slot - k, T), 0.0) / W;
      EXPECT_DOUBLE_EQ(target.value_per_kwh, spec.unserved_eur_per_kwh * (1.0 + spec.departure_priority * sooner));
    }
    stations_with_two += expected.size() >= 2;
    EXPECT_DOUBLE_EQ(c.gamma, spec.gamma);
    EXPECT_DOUBLE_EQ(c.eta, spec.eta);
    EXPECT_DOUBLE_EQ(c.energy_weight, spec.energy_weight);
    for (int t = 0; t < T; t += 5)
      EXPECT_DOUBLE_EQ(c.price_per_kwh[t], PricePerKwh(in.data, spec.tariff, config.clock, k + t));
  }
  EXPECT_GT(stations_with_two, 0) << "the default scenario should have a station with two sessions";
}

// A ranking window W (station.departure_priority_slots): a session leaving within W slots of k
// is worth v*(1 + rho*(W - to)/W), one leaving later exactly v, whatever the horizon's length.
// Checked by hand on a rho = 8, W = 8 fleet: leaving in 1 slot is worth 8 v, in 4 slots 5 v.
TEST(HorizonBuilder, RankingWindowRanksOnlyTheSessionsLeavingSoon) {
  const FleetInputs in = LoadFleetInputs(LoadFleetConfig(
      testing::FleetYaml(), {"station.departure_priority=8", "station.departure_priority_slots=8"}));
  int soon = 0, later = 0;
  for (int64_t k : {60, 70, 80}) {
    const FleetHorizon h = BuildFleetHorizon(in.config, in.data, in.sessions, {}, k);
    for (int i = 0; i < h.stations; ++i) {
      const double v = in.config.station_specs[i].unserved_eur_per_kwh;
      for (const EnergyTarget& target : std::get<PevStationCost>(h.problem.costs[i]).targets) {
        if (target.to_slot >= 8) {
          EXPECT_DOUBLE_EQ(target.value_per_kwh, v) << "station " << i << " leaving at +" << target.to_slot;
          ++later;
          continue;
        }
        ++soon;
        EXPECT_DOUBLE_EQ(target.value_per_kwh, v * (9.0 - target.to_slot)) << "station " << i;
      }
    }
  }
  EXPECT_GT(soon, 0) << "some EV should leave within 8 slots of k";
  EXPECT_GT(later, 0) << "some EV should stay longer than 8 slots";
}

// The default, `plugged_in`: a horizon holds only the EV plugged in at k, never a future one.
TEST(HorizonBuilder, PluggedInHorizonHoldsNoFutureSession) {
  const FleetInputs& in = Inputs();
  ASSERT_EQ(in.config.arrivals, ArrivalInfo::kPluggedIn);
  int future_sessions_seen = 0;
  for (int64_t k : {0, 30, 64, 80}) {
    const FleetHorizon h = Build(k);
    for (int i = 0; i < h.stations; ++i) {
      const int plugged = SessionPluggedAt(in.sessions, i, k);
      EXPECT_EQ(h.target_sessions[i], plugged < 0 ? std::vector<int>{} : std::vector<int>{plugged});
      for (int t = 0; t < h.problem.slots; ++t) {
        const bool expected = plugged >= 0 && k + t < in.sessions[plugged].departure_slot;
        EXPECT_EQ(h.problem.IsActive(i, t), expected) << "k " << k << " station " << i << " slot " << t;
      }
      for (const Session& s : in.sessions)
        future_sessions_seen += s.station == i && s.arrival_slot > k && s.arrival_slot < k + h.problem.slots;
    }
  }
  EXPECT_GT(future_sessions_seen, 0) << "the check needs future arrivals to leave out";
}

// A warm-started horizon gets fleet.arrival_max_iterations when an EV no plan covered has
// arrived, and the warm budget otherwise.
TEST(HorizonBuilder, AnArrivalSinceThePlanGetsTheArrivalBudget) {
  const FleetInputs& in = Inputs();
  FleetConfig config = in.config;
  config.warm_max_iterations = 600;
  config.arrival_max_iterations = 1500;
  for (double power : {0.0, 1.0}) {
    FleetState state;
    state.delivered_kwh.assign(in.sessions.size(), 0.0);
    for (int i = 0; i < config.stations; ++i) state.plan_before.push_back({63, std::vector<double>(config.slots, power)});
    const FleetHorizon h = BuildFleetHorizon(config, in.data, in.sessions, state, 64);
    ASSERT_TRUE(h.warm_started);
    // power 0: every plugged-in EV is new to the plan; power 1: the plan covers them all.
    EXPECT_EQ(h.termination.max_iterations, power == 0.0 ? 1500 : 600) << "plan power " << power;
  }
}

// The default cold start: every EV plugged in at k spread evenly over its stay at the power that
// would fill it (within its limit), computed here from the scenario rows; s = P - sum x.
TEST(HorizonBuilder, FillStartSpreadsEachSessionsNeedOverItsStay) {
  const FleetInputs& in = Inputs();
  ASSERT_TRUE(in.config.fill_start);
  const int64_t k = 64;
  const FleetHorizon h = Build(k);
  const int n = h.stations, T = h.problem.slots;
  EXPECT_LE(BalanceErrorAbs(h.problem, h.x0), 1e-12);
  int filled = 0;
  for (int i = 0; i < n; ++i) {
    const int j = SessionPluggedAt(in.sessions, i, k);
    const StationSpec& spec = in.config.station_specs[i];
    for (int t = 0; t < T; ++t) {
      double expected = 0.0;
      if (j >= 0 && k + t < in.sessions[j].departure_slot) {
        const Session& s = in.sessions[j];
        const int64_t stay = std::min<int64_t>(s.departure_slot - k, T);
        expected = std::min(std::min(spec.p_max_kw, s.max_power_kw), s.energy_kwh / (spec.eta * 0.25 * stay));
      }
      EXPECT_NEAR(h.x0(i, t), expected, 1e-12) << "station " << i << " slot " << t;
    }
    filled += j >= 0;
  }
  EXPECT_GT(filled, 0);
}

TEST(HorizonBuilder, GraphIsStationsPlusAHubAndTheSameForEveryHorizon) {
  const FleetInputs& in = Inputs();
  const FleetHorizon a = Build(64), b = Build(65);
  const int n = a.stations;
  ASSERT_EQ(a.graph.nodes, n + 1);
  EXPECT_TRUE(a.graph.IsConnected());
  ASSERT_GE(a.graph.edges.size(), static_cast<size_t>(n));
  const size_t station_edges = a.graph.edges.size() - n;
  for (size_t e = 0; e < a.graph.edges.size(); ++e) {
    const Edge& edge = a.graph.edges[e];
    EXPECT_LT(edge.i, edge.j);
    if (e < station_edges) {
      EXPECT_LT(edge.j, n) << "station edges first";
      if (e > 0) {
        EXPECT_TRUE(std::make_pair(a.graph.edges[e - 1].i, a.graph.edges[e - 1].j) < std::make_pair(edge.i, edge.j));
      }
    } else {
      EXPECT_EQ(edge.i, static_cast<int>(e - station_edges));
      EXPECT_EQ(edge.j, n);
      EXPECT_EQ(edge.w, in.config.hub_weight);
    }
  }
  // Erdős–Rényi p = 0.2 on 40 nodes: about 156 edges expected.
  EXPECT_GT(station_edges, 100u);
  EXPECT_LT(station_edges, 220u);
  ASSERT_EQ(a.graph.edges.size(), b.graph.edges.size());
  for (size_t e = 0; e < a.graph.edges.size(); ++e) EXPECT_EQ(a.graph.edges[e].j, b.graph.edges[e].j);
  EXPECT_NE(a.noise.seed, b.noise.seed) << "horizons draw independent noise";
  const FleetHorizon again = Build(64);
  EXPECT_EQ(again.noise.seed, a.noise.seed);
  EXPECT_EQ(again.problem.active, a.problem.active);
  EXPECT_EQ(again.problem.b, a.problem.b);
}

TEST(HorizonBuilder, InputsThatDoNotFitAreReported) {
  const FleetInputs& in = Inputs();
  FleetHorizon h;
  std::string error;
  FleetState state;
  state.delivered_kwh = {1.0};
  EXPECT_FALSE(BuildFleetHorizon(in.config, in.data, in.sessions, state, 0, &h, &error));
  EXPECT_NE(error.find("delivered"), std::string::npos) << error;
  std::vector<Session> sessions = in.sessions;
  sessions.push_back({in.config.stations, 0, 4, 1, 40, 11, "X"});
  EXPECT_FALSE(BuildFleetHorizon(in.config, in.data, sessions, {}, 0, &h, &error));
  EXPECT_NE(error.find("station"), std::string::npos) << error;
  FleetConfig config = in.config;
  config.station_specs[3].tariff = "nowhere";
  EXPECT_FALSE(BuildFleetHorizon(config, in.data, in.sessions, {}, 0, &h, &error));
  EXPECT_THROW(BuildFleetHorizon(config, in.data, in.sessions, {}, 0), std::invalid_argument);
}

TEST(HorizonBuilder, IpoptOptimumOfTheDefaultHorizonIsPhysical) {
  // With reservations known the evening's demand exceeds the cap (the plugged-in EVs alone
  // do not), so the cap binds and some targets are left short.
  const FleetInputs& in = Inputs();
  FleetConfig config = in.config;
  config.arrivals = ArrivalInfo::kKnown;
  const FleetHorizon h = BuildFleetHorizon(config, in.data, in.sessions, {}, config.horizon);
  const Problem& p = h.problem;
  const int n = h.stations;
  const CentralisedSolution opt = SolveCentralised(p, IpoptOptions{});
  ASSERT_TRUE(opt.ok()) << opt.BriefReport();
  EXPECT_TRUE(std::isfinite(opt.f_star));
  EXPECT_LT(BalanceErrorRel(p, opt.x_star), 1e-8);
  // KKT (Lemma 1): every active agent's gradient is the same in each slot. The costs are C^1
  // (squared penalties), so there is no kink to excuse a spread.
  // KKT (Lemma 1) with the exact energy kink (centralised/energy_kkt.hpp).
  const testing::EnergyKktCounts kkt = testing::ExpectEnergyKkt(p, opt.x_star, opt.lambda_star, 1e-4);
  double deficit = 0.0;
  int binding = 0;
  for (int i = 0; i < n; ++i) {
    const auto& c = std::get<PevStationCost>(p.costs[i]);
    const double* xi = opt.x_star.row(i).data();
    for (const EnergyTarget& target : c.targets) {
      for (int t = target.from_slot; t < target.to_slot; ++t) {
        if (!p.IsActive(i, t)) continue;
        // Soft box (squared penalty, weight 10): within 2 % of this EV's limits.
        EXPECT_LE(xi[t], 1.02 * target.p_max_kw) << "station " << i << " slot " << t;
        EXPECT_GE(xi[t], -0.01 * target.p_max_kw) << "station " << i << " slot " << t;
      }
      const double e = c.Shortfall(target, xi, p.ActiveRow(i));
      EXPECT_GE(e, -1e-6) << "no session gets more than it asked for, station " << i;
      deficit += e;
    }
    for (int t = 0; t < p.slots; ++t)
      if (!p.IsActive(i, t)) {
        EXPECT_EQ(xi[t], 0.0) << "power while unplugged, station " << i << " slot " << t;
      }
  }
  EXPECT_GT(kkt.kinked, 0) << "firm targets: some sessions are filled exactly";
  for (int t = 0; t < p.slots; ++t) {
    EXPECT_GE(opt.x_star(n, t), -1.0) << "capacity overshoot at slot " << t;
    binding += opt.x_star(n, t) < 1e-3 * std::fabs(p.b[t]);
  }
  EXPECT_GT(binding, 0) << "the default transformer rating should bind at the evening peak";
  EXPECT_GT(deficit, 0.0) << "a binding cap leaves some energy undelivered";
}

}  // namespace
}  // namespace pevsched
