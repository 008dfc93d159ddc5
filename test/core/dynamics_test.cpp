// Properties of the dynamics that need no centralised solver: anytime feasibility (Lemma 2),
// node == edge without noise, exact balance in edge mode under noise, determinism.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/dynamics/adaptive_step.hpp"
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

TEST(Psi, AccelSignOddBitForBitOnRandomArguments) {
  // Also through the table-driven |u|^0.4 and the std::pow / sqrt branches, on arguments of
  // every binary exponent (subnormals, huge values, infinity included).
  std::mt19937_64 rng(3);
  for (double mu1 : {0.4, 0.5, 0.3}) {
    const AccelSignPsi accel{mu1, 2.0, 1.0};
    for (int n = 0; n < 200000; ++n) {
      const double u = std::bit_cast<double>(rng() & 0x7fffffffffffffffULL);
      if (std::isnan(u)) continue;
      const double plus = accel(u), minus = -accel(-u);
      ASSERT_EQ(std::memcmp(&plus, &minus, sizeof plus), 0) << u;
    }
  }
}

TEST(Psi, AccelSignPowerIsWithinHalfAnUlpOfTheExactPower) {
  // |u|^mu1 for mu1 = 0.4 is table-driven (psi.hpp); the reference is powl at 64-bit precision,
  // whose own error (~1e-19 relative) is a thousandth of a double ulp. Within 0.5 ulp means
  // correctly rounded except where the exact value lies within a few thousandths of an ulp of
  // a midpoint; the bound allows those.
  if (std::numeric_limits<long double>::digits < 64) GTEST_SKIP() << "no extended long double";
  std::mt19937_64 rng(5);
  double worst = 0.0, worst_at = 0.0;
  int64_t rounded_away = 0;
  constexpr int kN = 2000000;
  for (int n = 0; n < kN; ++n) {
    double a;
    if (n % 2) {  // any normal double
      a = std::ldexp(1.0 + (rng() >> 11) * 0x1p-53, static_cast<int>(rng() % 2046) - 1022);
    } else {  // the range gradients differ by in practice, 1e-9 .. 1e4
      a = std::pow(10.0, -9.0 + 13.0 * ((rng() >> 11) * 0x1p-53));
    }
    const double got = AbsPower(a, 0.4);
    const long double exact = std::pow(static_cast<long double>(a), static_cast<long double>(0.4));
    int e;
    std::frexp(static_cast<double>(exact), &e);
    const double ulps = static_cast<double>(std::fabs((got - exact) / std::ldexp(1.0L, e - 53)));
    if (ulps > worst) worst = ulps, worst_at = a;
    rounded_away += ulps > 0.5;
  }
  EXPECT_LT(worst, 0.51) << "at a = " << worst_at;
  EXPECT_LT(rounded_away, kN / 1000);
  // The special cases: 0, subnormal, infinity, and the other mu1 branches.
  EXPECT_EQ(AbsPower(0.0, 0.4), 0.0);
  EXPECT_EQ(AbsPower(5e-324, 0.4), std::pow(5e-324, 0.4));
  EXPECT_EQ(AbsPower(INFINITY, 0.4), INFINITY);
  EXPECT_EQ(AbsPower(32.0, 0.4), 4.0);
  EXPECT_EQ(AbsPower(0.7, 0.5), std::sqrt(0.7));
  EXPECT_EQ(AbsPower(0.7, 0.3), std::pow(0.7, 0.3));
}

TEST(Kernel, SimulatorMatchesSlotBySlotDrawsAndTheFleetsNonlinearity) {
  // The kernel takes the noise from one stream per edge and iteration, in batches, through the
  // templated rules of edge_update.hpp. Replaying each iteration from the observed (x, z) with
  // NoiseModel::Draw per slot, the ψ functor and AdaptStep, edge by edge in graph order, must
  // give the kernel's next x bit for bit, for accel-sign and adaptive-sign in both accountings.
  const Instance in = MakeInstance(12, 5, 21);
  const int T = in.problem.slots;
  const NoiseModel noise(NoiseOptions{NoiseKind::kGaussian, 0.3});
  for (DynamicsKind kind : {DynamicsKind::kAccelSign, DynamicsKind::kAdaptiveSign})
    for (Accounting mode : {Accounting::kEdge, Accounting::kNode}) {
      const DynamicsOptions d = Options(kind, mode);
      const AccelSignPsi psi{d.mu1, d.mu2, d.mu2_clip};  // adaptive-sign does not read it
      std::vector<AgentMatrix> xs, zs;
      RunDynamics(in, noise, d, 40, [&](const IterationView& v) {
        xs.push_back(v.x);
        zs.push_back(v.z);
      });
      ASSERT_EQ(xs.size(), 41u);
      // adaptive-sign's per (holder, edge, slot) step and last sign, as AdaptiveStepState.
      const size_t cells = in.graph.edges.size() * T;
      std::vector<double> step[2] = {std::vector<double>(cells, d.dt),
                                     std::vector<double>(cells, d.dt)};
      std::vector<signed char> last[2] = {std::vector<signed char>(cells, 0),
                                          std::vector<signed char>(cells, 0)};
      for (size_t k = 0; k + 1 < xs.size(); ++k) {
        AgentMatrix x = xs[k];
        const AgentMatrix& z = zs[k];
        for (size_t n = 0; n < in.graph.edges.size(); ++n) {
          const Edge& e = in.graph.edges[n];
          const double wdt = e.w * d.dt, ai = 1.0 / in.problem.a[e.i], aj = 1.0 / in.problem.a[e.j];
          for (int t = 0; t < T; ++t) {
            const double u = z(e.i, t) - z(e.j, t);
            const double nu_i = noise.Draw(e.i, e.j, k, t);
            const double nu_j = noise.Draw(e.j, e.i, k, t);
            const size_t c = n * T + t;
            if (kind == DynamicsKind::kAdaptiveSign) {
              const double s_i = Sgn(u + nu_i);
              const double q_i = e.w * AdaptStep(d, s_i, &step[0][c], &last[0][c]) * s_i;
              x(e.i, t) -= q_i * ai;
              if (mode == Accounting::kEdge) {
                x(e.j, t) += q_i * aj;
              } else {
                const double s_j = Sgn(-u + nu_j);
                x(e.j, t) -= e.w * AdaptStep(d, s_j, &step[1][c], &last[1][c]) * s_j * aj;
              }
            } else if (mode == Accounting::kEdge) {
              const double q = wdt * psi(u + nu_i);
              x(e.i, t) -= q * ai;
              x(e.j, t) += q * aj;
            } else {
              x(e.i, t) -= wdt * psi(u + nu_i) * ai;
              x(e.j, t) -= wdt * psi(-u + nu_j) * aj;
            }
          }
        }
        ASSERT_EQ((x - xs[k + 1]).cwiseAbs().maxCoeff(), 0.0)
            << ToString(kind) << "/" << ToString(mode) << " k = " << k;
      }
      EXPECT_GT((xs.back() - xs.front()).cwiseAbs().maxCoeff(), 1e-3)
          << ToString(kind) << "/" << ToString(mode);
    }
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
