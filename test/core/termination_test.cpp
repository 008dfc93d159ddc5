// Termination: the neighbour-only spread consensus fires exactly when the true spread at the
// start of a window is below the tolerance; the drift criterion returns the last clean iterate.
#include <gtest/gtest.h>

#include "core/dynamics/allocation_solver.hpp"
#include "core/graph/generators.hpp"
#include "core/problem/paper_instance.hpp"
#include "core/termination/spread_consensus.hpp"

namespace pevsched {
namespace {

struct Scenario {
  Problem problem;
  Graph graph;
  EdgeSchedule schedule;
};

Scenario Make(Topology topology, int n) {
  QuadraticBoxInstanceOptions o;
  o.agents = n;
  o.slots = 2;
  o.b = {50.0 * n, 70.0 * n};
  o.g = {0.5, 1.0};
  o.penalty.kind = PenaltyKind::kSquaredHinge;
  Scenario s{MakeQuadraticBoxInstance(o), {}, {}};
  GraphOptions g;
  g.topology = topology;
  g.nodes = n;
  std::string error;
  EXPECT_TRUE(MakeGraph(g, &s.graph, &error)) << error;
  s.schedule = EdgeSchedule(s.graph, {});
  return s;
}

TEST(SpreadTermination, FiresOnTheFirstWindowWhoseStartingSpreadIsBelowTolerance) {
  const Scenario s = Make(Topology::kPath, 15);  // diameter 14: consensus needs the full window
  DynamicsOptions d;
  d.kind = DynamicsKind::kLinear;
  d.dt = 0.1;
  TerminationOptions t;
  t.max_iterations = 100000;
  t.spread_tolerance = 1e-3;
  AllocationSolver solver(s.problem, s.graph, s.schedule, NoiseModel{}, d, t);
  std::vector<double> spread;
  const AllocationSummary r = solver.Solve(EqualShareStart(s.problem), [&](const IterationView& v) {
    spread.push_back(GradientSpread(s.problem, v.z));
  });
  ASSERT_EQ(r.criterion, TerminationCriterion::kGradientSpread);
  const int window = s.graph.Diameter() + 1;
  ASSERT_EQ(r.iterations % window, 0);
  EXPECT_LT(spread[r.iterations - window], t.spread_tolerance);
  // No window before qualified, else it would have stopped there; and there were some, so this
  // is checked (the path starts far from consensus).
  ASSERT_GE(r.iterations, 3 * window);
  for (int start = 0; start < r.iterations - window; start += window)
    EXPECT_GE(spread[start], t.spread_tolerance) << "window starting at " << start;
}

TEST(SpreadTermination, ATooShortWindowUnderestimatesOnAPath) {
  // With a window shorter than the diameter the agents at the ends never hear of each other:
  // the estimate is smaller than the truth. This is why the default window is B·diameter + 1.
  const Scenario s = Make(Topology::kPath, 15);
  DynamicsOptions d;
  d.kind = DynamicsKind::kLinear;
  d.dt = 0.1;
  TerminationOptions t;
  t.max_iterations = 100000;
  t.spread_tolerance = 1e-3;
  t.spread_window = 3;
  std::vector<double> spread;
  AllocationSolver solver(s.problem, s.graph, s.schedule, NoiseModel{}, d, t);
  const AllocationSummary r = solver.Solve(EqualShareStart(s.problem), [&](const IterationView& v) {
    spread.push_back(GradientSpread(s.problem, v.z));
  });
  ASSERT_EQ(r.criterion, TerminationCriterion::kGradientSpread);
  EXPECT_GT(spread[r.iterations - 3], t.spread_tolerance);
}

// The window is B·diameter + 1 when the criterion is on, and the diameter is not even computed
// when it is off: a path of n nodes has diameter n − 1 (independent of the bounding search).
TEST(SpreadTermination, WindowIsTheDiameterBoundOnlyWhenTheCriterionIsOn) {
  const Scenario s = Make(Topology::kPath, 12);
  TerminationOptions on;
  on.spread_tolerance = 1e-3;
  EXPECT_EQ(SpreadWindow(on, s.schedule, s.graph), 12);
  on.spread_window = 5;
  EXPECT_EQ(SpreadWindow(on, s.schedule, s.graph), 5);
  TerminationOptions off;
  EXPECT_EQ(SpreadWindow(off, s.schedule, s.graph), 1);
}

TEST(DriftTermination, NodeModeUnderNoiseStopsAndReturnsTheCleanIterate) {
  const Scenario s = Make(Topology::kComplete, 10);
  DynamicsOptions d;
  d.kind = DynamicsKind::kSign;
  d.mode = Accounting::kNode;
  d.dt = 0.01;
  TerminationOptions t;
  t.max_iterations = 100000;
  t.drift_tolerance = 1e-6;
  NoiseModel noise(NoiseOptions{NoiseKind::kGaussian, 0.05});
  AllocationSolver solver(s.problem, s.graph, s.schedule, noise, d, t);
  const AllocationSummary r = solver.Solve(EqualShareStart(s.problem));
  ASSERT_EQ(r.criterion, TerminationCriterion::kFeasibilityDrift);
  EXPECT_EQ(r.result_iteration, r.iterations - 1);
  EXPECT_LE(BalanceErrorRel(s.problem, r.x), 1e-6 + 1e-12);
  EXPECT_LT(r.iterations, 100000);
}

}  // namespace
}  // namespace pevsched

namespace pevsched {
namespace {

// The one rule the simulator and the fleet share: its order and its thresholds.
TEST(CheckTermination, OrderAndThresholds) {
  TerminationOptions o;
  o.max_iterations = 100;
  o.max_time = 2.0;
  o.spread_tolerance = 1e-3;
  o.drift_tolerance = 1e-6;
  TerminationInputs in;
  in.iteration = 50;
  in.time = 0.5;
  EXPECT_FALSE(CheckTermination(o, in).has_value());
  in.spread_estimate = 2e-3;  // a window ended, not yet below the tolerance
  EXPECT_FALSE(CheckTermination(o, in).has_value());
  in.spread_estimate = 5e-4;
  EXPECT_EQ(CheckTermination(o, in), TerminationCriterion::kGradientSpread);
  in.balance = in.balance0 + 2e-6;  // drift beats the spread
  EXPECT_EQ(CheckTermination(o, in), TerminationCriterion::kFeasibilityDrift);
  in.finite = false;  // divergence beats everything
  EXPECT_EQ(CheckTermination(o, in), TerminationCriterion::kDiverged);

  TerminationInputs start;  // iteration 0 never drifts: there is no previous iterate
  start.balance = 1.0;
  EXPECT_FALSE(CheckTermination(o, start).has_value());
  TerminationInputs budget;
  budget.iteration = 100;
  budget.time = 2.5;  // both budgets are spent: the iteration budget is reported
  EXPECT_EQ(CheckTermination(o, budget), TerminationCriterion::kIterationBudget);
  budget.iteration = 99;
  EXPECT_EQ(CheckTermination(o, budget), TerminationCriterion::kTimeBudget);
  o.max_time = 0.0;  // off
  EXPECT_FALSE(CheckTermination(o, budget).has_value());
}

}  // namespace
}  // namespace pevsched
