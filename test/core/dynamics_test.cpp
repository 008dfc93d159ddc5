// Properties of the dynamics that need no centralised solver: anytime feasibility (Lemma 2),
// node == edge without noise, exact balance in edge mode under noise, determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "core/dynamics/allocation_solver.hpp"
#include "core/dynamics/psi.hpp"
#include "core/graph/generators.hpp"
#include "core/problem/paper_instance.hpp"

namespace pevsched {
namespace {

constexpr DynamicsKind kAll[] = {DynamicsKind::kSign,        DynamicsKind::kAccelSign,
                                 DynamicsKind::kLinear,      DynamicsKind::kAccelLinear,
                                 DynamicsKind::kFiniteTime,  DynamicsKind::kSaturated,
                                 DynamicsKind::kAdaptiveSign};

struct Instance {
  Problem problem;
  Graph graph;
  EdgeSchedule schedule;
};

Instance MakeInstance(int n, int slots, uint64_t seed, int switching = 1) {
  QuadraticBoxInstanceOptions o;
  o.agents = n;
  o.slots = slots;
  o.b.clear();
  for (int t = 0; t < slots; ++t) o.b.push_back(60.0 * n + 7.0 * t);
  o.a = {0.5, 2.0};
  o.g = {0.01, 0.05};
  o.seed = seed;
  Instance in{MakeQuadraticBoxInstance(o), {}, {}};
  GraphOptions g;
  g.nodes = n;
  g.p = 0.3;
  g.seed = seed + 1;
  std::string error;
  EXPECT_TRUE(MakeGraph(g, &in.graph, &error)) << error;
  EdgeScheduleOptions s;
  s.switching_groups = switching;
  in.schedule = EdgeSchedule(in.graph, s);
  return in;
}

DynamicsOptions Options(DynamicsKind kind, Accounting mode) {
  DynamicsOptions d;
  d.kind = kind;
  d.mode = mode;
  d.dt = kind == DynamicsKind::kLinear ? 0.5 : 0.02;
  if (kind == DynamicsKind::kAccelLinear) d.alpha = 0.5, d.beta = 0.5;
  return d;
}

AllocationSummary RunDynamics(const Instance& in, const NoiseModel& noise, const DynamicsOptions& d,
                      int iterations, const IterationObserver& obs = {}) {
  TerminationOptions term;
  term.max_iterations = iterations;
  AllocationSolver solver(in.problem, in.graph, in.schedule, noise, d, term);
  std::string error;
  EXPECT_TRUE(solver.IsValid(&error)) << error;
  return solver.Solve(EqualShareStart(in.problem), obs);
}

TEST(AnytimeFeasibility, EveryDynamicsKeepsTheBalanceWithoutNoise) {
  const Instance in = MakeInstance(20, 3, 11);
  for (DynamicsKind kind : kAll)
    for (Accounting mode : {Accounting::kNode, Accounting::kEdge}) {
      double worst = 0.0;
      RunDynamics(in, NoiseModel{}, Options(kind, mode), 400, [&](const IterationView& v) {
        // Computed here from x, independently of the solver's own monitor.
        Eigen::VectorXd sum = -in.problem.b;
        for (int i = 0; i < in.problem.agents(); ++i) sum += in.problem.a[i] * v.x.row(i).transpose();
        worst = std::max(worst, sum.cwiseAbs().maxCoeff() / in.problem.b.cwiseAbs().maxCoeff());
      });
      EXPECT_LE(worst, 1e-9) << ToString(kind) << "/" << ToString(mode);
    }
}

TEST(AnytimeFeasibility, EdgeModeIsExactUnderNoise) {
  const Instance in = MakeInstance(20, 2, 12);
  NoiseOptions gaussian{NoiseKind::kGaussian, 0.5};
  NoiseOptions impulsive{NoiseKind::kImpulsive, 0.05};
  impulsive.outlier_probability = 0.05;
  impulsive.outlier_std = 20.0;
  for (const NoiseOptions& no : {gaussian, impulsive})
    for (DynamicsKind kind : kAll) {
      const AllocationSummary s =
          RunDynamics(in, NoiseModel(no), Options(kind, Accounting::kEdge), 500);
      EXPECT_LE(s.max_balance_error, 1e-9) << ToString(kind) << " " << ToString(no.kind);
    }
}

TEST(AnytimeFeasibility, NodeModeDriftsUnderNoise) {
  // The contrast that makes the previous test meaningful: node accounting loses balance.
  const Instance in = MakeInstance(20, 2, 12);
  const AllocationSummary s = RunDynamics(in, NoiseModel(NoiseOptions{NoiseKind::kGaussian, 0.5}),
                                  Options(DynamicsKind::kSign, Accounting::kNode), 500);
  EXPECT_GT(s.max_balance_error, 1e-6);
}

TEST(Accounting, NodeAndEdgeAreIdenticalWithoutNoise) {
  const Instance in = MakeInstance(16, 4, 13);
  for (DynamicsKind kind : kAll) {
    std::vector<AgentMatrix> node, edge;
    RunDynamics(in, NoiseModel{}, Options(kind, Accounting::kNode), 300,
        [&](const IterationView& v) { node.push_back(v.x); });
    RunDynamics(in, NoiseModel{}, Options(kind, Accounting::kEdge), 300,
        [&](const IterationView& v) { edge.push_back(v.x); });
    ASSERT_EQ(node.size(), edge.size());
    double worst = 0.0;
    for (size_t k = 0; k < node.size(); ++k)
      worst = std::max(worst, (node[k] - edge[k]).cwiseAbs().maxCoeff());
    EXPECT_EQ(worst, 0.0) << ToString(kind);
    // And the runs actually moved: a frozen run would pass the equality trivially.
    EXPECT_GT((node.back() - node.front()).cwiseAbs().maxCoeff(), 1e-3) << ToString(kind);
  }
}

TEST(Determinism, SameSeedSameTrajectoryOtherSeedOtherTrajectory) {
  const Instance in = MakeInstance(16, 2, 14);
  NoiseOptions no{NoiseKind::kGaussian, 0.1};
  const auto d = Options(DynamicsKind::kAccelSign, Accounting::kNode);
  const AgentMatrix x1 = RunDynamics(in, NoiseModel(no), d, 200).x;
  const AgentMatrix x2 = RunDynamics(in, NoiseModel(no), d, 200).x;
  no.seed = 99;
  const AgentMatrix x3 = RunDynamics(in, NoiseModel(no), d, 200).x;
  EXPECT_EQ((x1 - x2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((x1 - x3).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Psi, EveryNonlinearityIsOddBitForBit) {
  const AccelSignPsi accel{0.4, 2.0, 1.0};
  const FiniteTimePsi ft{0.5}, ft3{0.3};
  const SaturatedPsi sat{0.7};
  for (double u : {0.0, 1e-300, 1e-7, 0.3, 0.99, 1.0, 2.5, 1e6}) {
    EXPECT_EQ(Sgn(-u), -Sgn(u));
    EXPECT_EQ(accel(-u), -accel(u));
    EXPECT_EQ(ft(-u), -ft(u));
    EXPECT_EQ(ft3(-u), -ft3(u));
    EXPECT_EQ(sat(-u), -sat(u));
  }
  EXPECT_EQ(Sgn(0.0), 0.0);
  EXPECT_EQ(accel(0.0), 0.0);
  // The μ2 term is clipped: beyond the clip ψ grows only through the μ1 term.
  EXPECT_NEAR(accel(10.0), 1.0 + std::pow(10.0, 0.4) + 1.0, 1e-12);
  EXPECT_NEAR(accel(0.5), 1.0 + std::pow(0.5, 0.4) + 0.25, 1e-12);
}

TEST(Divergence, NonFiniteStateStopsTheRun) {
  // A wildly large linear step diverges; the solver must say so rather than loop on NaN.
  const Instance in = MakeInstance(10, 1, 15);
  DynamicsOptions d = Options(DynamicsKind::kLinear, Accounting::kEdge);
  d.dt = 1e3;
  const AllocationSummary s = RunDynamics(in, NoiseModel{}, d, 100000);
  EXPECT_EQ(s.criterion, TerminationCriterion::kDiverged);
  EXPECT_LT(s.iterations, 100000);
}

}  // namespace
}  // namespace pevsched
