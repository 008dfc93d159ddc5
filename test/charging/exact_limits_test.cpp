// The exact limits (station.penalty: exact, grid.cap: exact; docs/design.md §3): Ipopt holds
// 0 <= x <= p_max and s >= 0 as bounds, the soft penalties are relaxations of them that tighten
// as their weights grow, and the dynamics' method of multipliers reaches the bounded optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "centralised/ipopt_solver.hpp"
#include "core/dynamics/allocation_solver.hpp"
#include "core/problem/hard_limits.hpp"
#include "core/problem/optimality_gap.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/horizon/fleet_builder.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

constexpr int64_t kHorizon = 72;  // the evening peak of the default weekday

// Every session of the day known and a 110 kW feeder: the evening's cap binds in the horizon.
FleetHorizon Build(std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"fleet.arrivals=known", "grid.transformer_kw=110"});
  const FleetInputs in = LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), sets));
  return BuildFleetHorizon(in.config, in.data, in.sessions, FleetState{}, kHorizon);
}

const std::vector<std::string> kExact = {"station.penalty=exact", "grid.cap=exact"};

// Largest step outside the box of any station slot, and largest overload, of x.
double BoxViolationKw(const Problem& p, const AgentMatrix& x) {
  double worst = 0.0;
  for (int i = 0; i + 1 < p.agents(); ++i) {
    const auto& c = std::get<PevStationCost>(p.costs[i]);
    for (int t = 0; t < p.slots; ++t)
      if (const EnergyTarget* target = c.TargetAt(t); target && p.IsActive(i, t))
        worst = std::max({worst, x(i, t) - target->p_max_kw, -x(i, t)});
  }
  return worst;
}
double OverloadKw(const Problem& p, const AgentMatrix& x) { return std::max(-x.row(p.agents() - 1).minCoeff(), 0.0); }

TEST(ExactLimits, IpoptHoldsThemAsBoundsAndTheSoftPenaltiesRelaxThem) {
  const IpoptOptions ipopt{.tolerance = 1e-10};
  const FleetHorizon exact = Build(kExact);
  const CentralisedSolution e = SolveCentralised(exact.problem, ipopt);
  ASSERT_TRUE(e.ok()) << e.BriefReport();
  EXPECT_LE(BoxViolationKw(exact.problem, e.x_star), 1e-7);
  EXPECT_LE(OverloadKw(exact.problem, e.x_star), 1e-7);
  EXPECT_LE(BalanceErrorRel(exact.problem, e.x_star), 1e-8);

  // Each soft problem is a relaxation of the exact one (its penalties are 0 on the exact feasible
  // set), so F*_soft <= F*_exact, and the heavier penalty gives the tighter bound.
  const CentralisedSolution light = SolveCentralised(Build({"station.penalty=squared_hinge", "grid.cap=soft"}).problem, ipopt);
  const CentralisedSolution heavy =
      SolveCentralised(Build({"station.penalty=squared_hinge", "grid.cap=soft",
                              "station.penalty_weight=100000", "grid.sigma_g=100000"}).problem, ipopt);
  ASSERT_TRUE(light.ok() && heavy.ok());
  const double tol = 1e-8 * std::abs(e.f_star);
  EXPECT_LE(light.f_star, heavy.f_star + tol);
  EXPECT_LE(heavy.f_star, e.f_star + tol);
  EXPECT_NEAR(heavy.f_star, e.f_star, 1e-4 * std::abs(e.f_star));
  // And a strict one here: the soft optimum gains by crossing a limit the exact one must keep.
  EXPECT_LT(light.f_star, e.f_star - 1e-6 * std::abs(e.f_star));
}

TEST(ExactLimits, TheDynamicsReachTheBoundedOptimumAndPlanWithinTheLimits) {
  const FleetHorizon h = Build(kExact);
  const CentralisedSolution opt = SolveCentralised(h.problem, IpoptOptions{.tolerance = 1e-10});
  ASSERT_TRUE(opt.ok());
  const AllocationSolver solver(h);
  std::string error;
  ASSERT_TRUE(solver.IsValid(&error)) << error;
  const AllocationSummary run = solver.Solve(h.x0);
  AgentMatrix plan = run.x;
  const int n = h.problem.agents() - 1;
  ProjectOntoHardLimits(h.problem, n, &plan);
  EXPECT_LE(BalanceErrorRel(h.problem, plan), 1e-9);
  EXPECT_LE(RelativeGap(TotalCost(h.problem, plan), opt.f_star), 5e-3);
  // The negotiated plan itself only chatters about the limits: its multipliers hold it there.
  EXPECT_LE(BoxViolationKw(h.problem, run.x), 0.05);
  EXPECT_LE(OverloadKw(h.problem, run.x), 0.05);
}

}  // namespace
}  // namespace pevsched
