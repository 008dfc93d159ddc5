// Ipopt's centralised optimum, checked against the independent KKT bisection (scalar family)
// and against KKT conditions and feasible perturbations (PEV horizons).
#include "centralised/energy_kkt.hpp"
#include "centralised/ipopt_solver.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "centralised/instances.hpp"
#include "centralised/kkt_bisection.hpp"

namespace pevsched {
namespace {

using testing::PaperInstance;
using testing::PaperSpec;
using testing::PevInstance;
using testing::PevSpec;

double Scale(const Eigen::VectorXd& v) { return std::max(1.0, v.cwiseAbs().maxCoeff()); }
double Scale(const AgentMatrix& m) { return std::max(1.0, m.cwiseAbs().maxCoeff()); }

CentralisedSolution SolveOk(const Problem& p) {
  CentralisedSolution s = SolveCentralised(p, IpoptOptions{});
  EXPECT_EQ(s.status, IpoptStatus::kSolved) << s.BriefReport();
  EXPECT_EQ(s.x_star.rows(), p.agents());
  EXPECT_EQ(s.x_star.cols(), p.slots);
  return s;
}

void ExpectAgreesWithBisection(const Problem& p) {
  const CentralisedSolution ip = SolveOk(p);
  const KktBisectionSolution kkt = SolveKktBisection(p);
  ASSERT_TRUE(kkt.ok()) << kkt.BriefReport();
  EXPECT_LE((ip.x_star - kkt.x).cwiseAbs().maxCoeff(), 1e-6 * Scale(kkt.x));
  EXPECT_NEAR(ip.f_star, kkt.f, 1e-8 * std::max(1.0, std::abs(kkt.f)));
  EXPECT_NEAR(ip.ipopt_objective, ip.f_star, 1e-8 * std::max(1.0, std::abs(kkt.f)));
  EXPECT_LE((ip.lambda_star - kkt.lambda).cwiseAbs().maxCoeff(), 1e-6 * Scale(kkt.lambda));
  EXPECT_LE(BalanceErrorRel(p, ip.x_star), 1e-8);
  // Ipopt cannot beat the true optimum by more than rounding.
  EXPECT_GE(ip.f_star, kkt.f - 1e-12 * std::max(1.0, std::abs(kkt.f)));
}

TEST(IpoptSolver, MultiplierIsTheMarginalPriceWithPositiveSign) {
  // f_i = x² with non-binding boxes, a = (1, 2), b = 5: x = (1, 2), f'_i/a_i = 2 for both.
  Problem p;
  p.a = Eigen::Vector2d(1.0, 2.0);
  p.b = Eigen::VectorXd::Constant(1, 5.0);
  for (int i = 0; i < 2; ++i)
    p.costs.emplace_back(
        QuadraticBoxCost{.g = 1.0, .c = 0.0, .x_min = -10.0, .x_max = 10.0, .penalty = {}});
  const CentralisedSolution s = SolveOk(p);
  EXPECT_NEAR(s.lambda_star[0], 2.0, 1e-8);
  EXPECT_NEAR(s.x_star(0, 0), 1.0, 1e-8);
  EXPECT_NEAR(s.x_star(1, 0), 2.0, 1e-8);
  EXPECT_NEAR(s.f_star, 5.0, 1e-8);
}

TEST(IpoptSolver, PaperInstanceMatchesKktBisection) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const Problem p = PaperInstance(seed);
    ExpectAgreesWithBisection(p);
  }
  const CentralisedSolution s = SolveCentralised(PaperInstance(1), IpoptOptions{});
  std::cout << "[paper n=40] " << s.BriefReport() << ", lambda* = " << s.lambda_star[0] << "\n";
}

TEST(IpoptSolver, RandomWeightsHingeMatchesKktBisection) {
  for (unsigned seed = 11; seed <= 15; ++seed) {
    SCOPED_TRACE(seed);
    ExpectAgreesWithBisection(PaperInstance(seed, PaperSpec{.random_a = true}));
  }
}

TEST(IpoptSolver, RandomWeightsSquaredHingeMatchesKktBisection) {
  for (unsigned seed = 21; seed <= 25; ++seed) {
    SCOPED_TRACE(seed);
    ExpectAgreesWithBisection(PaperInstance(
        seed, PaperSpec{.random_a = true, .penalty = PenaltyKind::kSquaredHinge,
                        .penalty_weight = 2.0}));
  }
}

TEST(IpoptSolver, MultiSlotWithMasksMatchesKktBisection) {
  for (unsigned seed = 31; seed <= 34; ++seed) {
    for (PenaltyKind kind : {PenaltyKind::kHinge, PenaltyKind::kSquaredHinge}) {
      SCOPED_TRACE(::testing::Message() << seed << " " << ToString(kind));
      ExpectAgreesWithBisection(PaperInstance(
          seed, PaperSpec{.agents = 30, .slots = 5, .b = 1800.0, .vary_b = true,
                          .random_a = true, .penalty = kind, .participation = 0.8}));
    }
  }
}

// Moves δ of grid power from agent i to agent j in slot t (a_i x_i −= δ, a_j x_j += δ), which
// keeps every coupling row; at the optimum no such move may lower F.
void ExpectNoImprovingFeasibleMove(const Problem& p, const AgentMatrix& x_star, unsigned seed) {
  std::mt19937_64 rng(seed);
  const double f_star = TotalCost(p, x_star);
  for (int trial = 0; trial < 400; ++trial) {
    const int t = std::uniform_int_distribution<int>(0, p.slots - 1)(rng);
    std::vector<int> on;
    for (int i = 0; i < p.agents(); ++i)
      if (p.IsActive(i, t)) on.push_back(i);
    if (on.size() < 2) continue;
    std::shuffle(on.begin(), on.end(), rng);
    const double delta = testing::Uniform(rng, -1.0, 1.0) * (trial % 2 ? 1e-2 : 1.0);
    AgentMatrix x = x_star;
    x(on[0], t) -= delta / p.a[on[0]];
    x(on[1], t) += delta / p.a[on[1]];
    EXPECT_GE(TotalCost(p, x) - f_star, -1e-10 * std::max(1.0, std::abs(f_star)))
        << "slot " << t << " agents " << on[0] << "->" << on[1] << " delta " << delta;
  }
}

// KKT at Ipopt's point, computed from CostGradient alone: z_i(t) equal across the active agents
// and equal to λ*(t).
void ExpectKkt(const Problem& p, const CentralisedSolution& s) {
  if (std::any_of(p.costs.begin(), p.costs.end(), [](const AgentCost& c) { return EnergyTargetCount(c) > 0; })) {
    testing::ExpectEnergyKkt(p, s.x_star, s.lambda_star, 1e-5);
    return;
  }
  AgentMatrix z;
  ScaledGradients(p, s.x_star, &z);
  const double scale = Scale(z);
  EXPECT_LE(GradientSpread(p, z), 1e-6 * scale);
  for (int t = 0; t < p.slots; ++t)
    for (int i = 0; i < p.agents(); ++i)
      if (p.IsActive(i, t)) {
        EXPECT_NEAR(z(i, t), s.lambda_star[t], 1e-6 * scale) << i << "," << t;
      }
}

TEST(IpoptSolver, PevHorizonsSatisfyKktAndResistFeasiblePerturbations) {
  // Near a squared-hinge kink that the optimum only just crosses (u* ~ 1e-6), the barrier leaves
  // an error of about mu/u* in that agent's gradient: at the default tol = 1e-10 capacity seed 3
  // shows a spread of 1e-5. The KKT check therefore solves at 1e-12; F* agrees at either.
  const IpoptOptions tight{.tolerance = 1e-12};
  for (GridMode mode : {GridMode::kCapacity, GridMode::kTracking}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE(::testing::Message() << ToString(mode) << " seed " << seed);
      const Problem p = PevInstance(seed, PevSpec{.grid_mode = mode});
      const CentralisedSolution s = SolveCentralised(p, tight);
      ASSERT_EQ(s.status, IpoptStatus::kSolved) << s.BriefReport();
      EXPECT_LE(BalanceErrorRel(p, s.x_star), 1e-8);
      EXPECT_NEAR(s.ipopt_objective, s.f_star, 1e-8 * std::max(1.0, std::abs(s.f_star)));
      ExpectKkt(p, s);
      ExpectNoImprovingFeasibleMove(p, s.x_star, 1000 + seed);
      for (int i = 0; i < p.agents(); ++i)
        for (int t = 0; t < p.slots; ++t)
          if (!p.IsActive(i, t)) {
            EXPECT_EQ(s.x_star(i, t), 0.0);
          }

      const CentralisedSolution loose = SolveOk(p);
      EXPECT_NEAR(loose.f_star, s.f_star, 1e-9 * std::abs(s.f_star));
      EXPECT_LE((loose.lambda_star - s.lambda_star).cwiseAbs().maxCoeff(),
                1e-6 * Scale(s.lambda_star));
      ExpectNoImprovingFeasibleMove(p, loose.x_star, 1500 + seed);
    }
  }
}

TEST(IpoptSolver, PevHorizonsWithExactHingeResistFeasiblePerturbations) {
  // At a hinge kink z_i is only a subgradient, so the spread test does not apply; optimality
  // is checked through perturbations instead.
  for (unsigned seed = 5; seed <= 8; ++seed) {
    SCOPED_TRACE(seed);
    const Problem p = PevInstance(seed, PevSpec{.penalty = PenaltyKind::kHinge,
                                                .penalty_weight = 1.0});
    const CentralisedSolution s = SolveOk(p);
    EXPECT_LE(BalanceErrorRel(p, s.x_star), 1e-8);
    EXPECT_NEAR(s.ipopt_objective, s.f_star, 1e-8 * std::max(1.0, std::abs(s.f_star)));
    ExpectNoImprovingFeasibleMove(p, s.x_star, 2000 + seed);
  }
}

TEST(IpoptSolver, EmptySlotWithDemandIsInfeasible) {
  Problem p = PaperInstance(1, PaperSpec{.agents = 3, .slots = 3});
  p.active = {1, 0, 1, 1, 0, 1, 1, 0, 1};  // nobody in slot 1, yet b(1) = 2500
  const CentralisedSolution s = SolveCentralised(p, IpoptOptions{});
  EXPECT_EQ(s.status, IpoptStatus::kInfeasible);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("slot 1"), std::string::npos) << s.message;
  EXPECT_NE(s.BriefReport().find("infeasible"), std::string::npos);
  EXPECT_EQ(s.x_star.rows(), 3);
  EXPECT_EQ(s.lambda_star.size(), 3);
}

TEST(IpoptSolver, EmptySlotWithoutDemandIsSkipped) {
  Problem p = PaperInstance(2, PaperSpec{.agents = 4, .slots = 3, .b = 200.0});
  p.active = {1, 0, 1, 1, 0, 1, 1, 0, 0, 1, 0, 0};
  p.b[1] = 0.0;
  const CentralisedSolution s = SolveOk(p);
  EXPECT_EQ(s.lambda_star[1], 0.0);
  EXPECT_EQ(s.x_star.col(1).cwiseAbs().maxCoeff(), 0.0);
  const KktBisectionSolution kkt = SolveKktBisection(p);
  ASSERT_TRUE(kkt.ok()) << kkt.BriefReport();
  EXPECT_NEAR(s.f_star, kkt.f, 1e-8 * std::abs(kkt.f));
}

TEST(IpoptSolver, InvalidInputsReturnStatusInsteadOfThrowing) {
  Problem p = PaperInstance(3, PaperSpec{.agents = 3});
  p.a[0] = -1.0;
  CentralisedSolution s = SolveCentralised(p, IpoptOptions{});
  EXPECT_EQ(s.status, IpoptStatus::kInvalidProblem);
  EXPECT_FALSE(s.message.empty());

  p = PaperInstance(3, PaperSpec{.agents = 3});
  p.b.resize(2);  // wrong length
  EXPECT_EQ(SolveCentralised(p, IpoptOptions{}).status, IpoptStatus::kInvalidProblem);

  p = PaperInstance(3, PaperSpec{.agents = 3});
  std::string error;
  EXPECT_FALSE(IpoptOptions{.tolerance = 0.0}.IsValid(&error));
  EXPECT_FALSE(error.empty());
  EXPECT_EQ(SolveCentralised(p, IpoptOptions{.tolerance = -1.0}).status,
            IpoptStatus::kInvalidOptions);
  EXPECT_EQ(SolveCentralised(p, IpoptOptions{.print_level = 99}).status,
            IpoptStatus::kInvalidOptions);
}

TEST(IpoptSolver, IterationBudgetIsReported) {
  const Problem p = PaperInstance(4);
  const CentralisedSolution s = SolveCentralised(p, IpoptOptions{.max_iterations = 1});
  EXPECT_EQ(s.status, IpoptStatus::kMaxIterations);
  EXPECT_STREQ(ToString(s.status), "max_iterations");
  EXPECT_EQ(s.iterations, 1);
  EXPECT_NE(s.message.find("Maximum_Iterations_Exceeded"), std::string::npos) << s.message;
  EXPECT_EQ(s.x_star.rows(), p.agents());
}

}  // namespace
}  // namespace pevsched
