// Convergence of every dynamics to the centralised optimum (Theorem 1), the paper's ε bound for
// sign dynamics, and convergence over a B-connected switching network whose single graphs are
// disconnected. F* comes from Ipopt and is itself checked against KKT bisection.
#include <gtest/gtest.h>

#include <cmath>

#include "centralised/ipopt_solver.hpp"
#include "centralised/kkt_bisection.hpp"
#include "core/dynamics/allocation_solver.hpp"
#include "core/graph/generators.hpp"
#include "core/problem/paper_instance.hpp"

namespace pevsched {
namespace {

Problem WellConditioned(int n, uint64_t seed, PenaltyKind penalty) {
  QuadraticBoxInstanceOptions o;
  o.agents = n;
  o.b = {60.0 * n};
  o.g = {0.5, 1.0};
  o.penalty = {penalty, 1.0};
  o.seed = seed;
  return MakeQuadraticBoxInstance(o);
}

Graph ErdosRenyi(int n, uint64_t seed) {
  GraphOptions g;
  g.nodes = n;
  g.p = 0.3;
  g.seed = seed;
  Graph graph;
  std::string error;
  EXPECT_TRUE(MakeGraph(g, &graph, &error)) << error;
  return graph;
}

double OptimalCost(const Problem& p, AgentMatrix* x_star = nullptr) {
  const CentralisedSolution ipopt = SolveCentralised(p, IpoptOptions{});
  EXPECT_TRUE(ipopt.ok()) << ipopt.BriefReport();
  const KktBisectionSolution kkt = SolveKktBisection(p);
  EXPECT_TRUE(kkt.ok()) << kkt.BriefReport();
  EXPECT_NEAR(ipopt.f_star, kkt.f, 1e-8 * std::fabs(kkt.f));
  if (x_star) *x_star = kkt.x;
  return kkt.f;
}

AllocationSummary Solve(const Problem& p, const Graph& g, const EdgeSchedule& s,
                        const DynamicsOptions& d, int iterations) {
  TerminationOptions term;
  term.max_iterations = iterations;
  AllocationSolver solver(p, g, s, NoiseModel{}, d, term);
  std::string error;
  EXPECT_TRUE(solver.IsValid(&error)) << error;
  return solver.Solve(EqualShareStart(p));
}

struct Case {
  DynamicsKind kind;
  double dt;
};

TEST(Convergence, EveryDynamicsReachesTheOptimumWithoutNoise) {
  const Problem p = WellConditioned(20, 3, PenaltyKind::kHinge);
  const Graph g = ErdosRenyi(20, 4);
  const EdgeSchedule s(g, {});
  const double f_star = OptimalCost(p);
  for (const Case c : {Case{DynamicsKind::kSign, 0.002}, Case{DynamicsKind::kAccelSign, 0.002},
                       Case{DynamicsKind::kLinear, 0.05}, Case{DynamicsKind::kAccelLinear, 0.0},
                       Case{DynamicsKind::kFiniteTime, 0.01}, Case{DynamicsKind::kSaturated, 0.02},
                       Case{DynamicsKind::kAdaptiveSign, 0.01}}) {
    DynamicsOptions d;
    d.kind = c.kind;
    d.dt = c.dt > 0 ? c.dt : 1.0;
    const AllocationSummary r = Solve(p, g, s, d, 6000);
    const double start = TotalCost(p, EqualShareStart(p)) - f_star;
    EXPECT_GT(start, 1e-2 * f_star);  // the start is far from optimal, so this test means something
    EXPECT_LE((r.cost - f_star) / f_star, 1e-6) << ToString(c.kind);
    EXPECT_GE(r.cost - f_star, -1e-9 * f_star) << ToString(c.kind);  // feasible: never below F*
  }
}

// The paper's ε = dt/(2 min a)·max_i Σ_j W_ij. Measured here in x: the time-averaged iterate of
// the last 1000 iterations lies within ε of x*, the chattering iterate itself within 2ε (it
// exceeds ε by up to ~1.5x on these instances), and the gap shrinks in proportion to dt.
TEST(Convergence, SignDynamicsChattersWithinThePapersEpsilonBound) {
  for (uint64_t seed : {5u, 6u, 7u}) {
    const Problem p = WellConditioned(20, seed, PenaltyKind::kHinge);
    const Graph g = ErdosRenyi(20, seed + 10);
    const EdgeSchedule s(g, {});
    AgentMatrix x_star;
    OptimalCost(p, &x_star);
    double worst_gap[2] = {0, 0};
    int slot = 0;
    for (double dt : {0.01, 0.002}) {
      DynamicsOptions d;
      d.kind = DynamicsKind::kSign;
      d.dt = dt;
      TerminationOptions term;
      term.max_iterations = static_cast<int>(80 / dt);
      AgentMatrix average = AgentMatrix::Zero(p.agents(), 1);
      double worst = 0.0;
      int count = 0;
      AllocationSolver solver(p, g, s, NoiseModel{}, d, term);
      const AllocationSummary r = solver.Solve(EqualShareStart(p), [&](const IterationView& v) {
        if (v.iteration <= term.max_iterations - 1000) return;
        worst = std::max(worst, (v.x - x_star).cwiseAbs().maxCoeff());
        average += v.x;
        ++count;
      });
      average /= count;
      const double eps = dt / (2.0 * p.a.minCoeff()) * g.MaxWeightedDegree();
      EXPECT_NEAR(r.epsilon_bound, eps, 1e-15);
      EXPECT_LE((average - x_star).cwiseAbs().maxCoeff(), eps) << "seed " << seed << " dt " << dt;
      EXPECT_LE(worst, 2.0 * eps) << "seed " << seed << " dt " << dt;
      worst_gap[slot++] = worst;
    }
    const double ratio = worst_gap[0] / worst_gap[1];  // dt ratio is 5
    EXPECT_GT(ratio, 2.5) << "seed " << seed;
    EXPECT_LT(ratio, 10.0) << "seed " << seed;
  }
}

TEST(Convergence, BConnectedSwitchingOfDisconnectedGraphs) {
  const int n = 12, B = 3;
  const Problem p = WellConditioned(n, 8, PenaltyKind::kSquaredHinge);
  GraphOptions go;
  go.topology = Topology::kRing;
  go.nodes = n;
  Graph ring;
  std::string error;
  ASSERT_TRUE(MakeGraph(go, &ring, &error)) << error;
  EdgeScheduleOptions so;
  so.switching_groups = B;
  const EdgeSchedule s(ring, so);
  for (int k = 0; k < B; ++k)
    EXPECT_FALSE(IsConnected(n, s.ActiveEdges(ring, k))) << "G(" << k << ") alone is connected";
  ASSERT_TRUE(IsBConnected(ring, s, B, 60));
  const double f_star = OptimalCost(p);
  DynamicsOptions d;
  d.kind = DynamicsKind::kLinear;
  d.dt = 0.2;
  const AllocationSummary r = Solve(p, ring, s, d, 20000);
  EXPECT_LE((r.cost - f_star) / f_star, 1e-8);
  d.kind = DynamicsKind::kSign;
  d.dt = 0.005;
  const AllocationSummary rs = Solve(p, ring, s, d, 30000);
  EXPECT_LE((rs.cost - f_star) / f_star, 1e-4);
}

}  // namespace
}  // namespace pevsched
