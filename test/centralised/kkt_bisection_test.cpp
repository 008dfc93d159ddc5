// The closed-form responses and the bisection, checked against brute force and hand solutions.
#include "centralised/kkt_bisection.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "centralised/instances.hpp"

namespace pevsched {
namespace {

using testing::PaperInstance;
using testing::PaperSpec;

// argmin of the strictly convex f(x) − λ a x by golden-section search, independent of the
// piecewise formulas.
double Phi(const QuadraticBoxCost& c, double a, double lambda, double x) {
  return c.g * x * x + c.c * x + c.penalty.Value(x - c.x_max) + c.penalty.Value(c.x_min - x) -
         lambda * a * x;
}

double BruteForceResponse(const QuadraticBoxCost& c, double a, double lambda) {
  double lo = -1e4, hi = 1e4;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int k = 0; k < 300; ++k) {
    const double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
    if (Phi(c, a, lambda, x1) < Phi(c, a, lambda, x2))
      hi = x2;
    else
      lo = x1;
  }
  return 0.5 * (lo + hi);
}

TEST(KktBisection, ResponseMatchesBruteForceMinimiser) {
  std::mt19937_64 rng(11);
  for (PenaltyKind kind : {PenaltyKind::kHinge, PenaltyKind::kSquaredHinge}) {
    for (int k = 0; k < 400; ++k) {
      QuadraticBoxCost c{.g = testing::Uniform(rng, 0.005, 0.05),
                         .c = testing::UniformOpenZero(rng, 5.0),
                         .x_min = 20.0,
                         .x_max = 100.0,
                         .penalty = {kind, testing::Uniform(rng, 0.1, 5.0)}};
      const double a = testing::Uniform(rng, 0.5, 2.0);
      const double lambda = testing::Uniform(rng, -5.0, 20.0);
      const double x = QuadraticBoxResponse(c, a, lambda);
      const double brute = BruteForceResponse(c, a, lambda);
      // Golden section resolves x only to ~sqrt(eps·|phi|/g); the objective is the sharp test.
      EXPECT_NEAR(x, brute, 1e-4) << ToString(kind) << " lambda " << lambda;
      EXPECT_LE(Phi(c, a, lambda, x), Phi(c, a, lambda, brute) + 1e-12 * (1.0 + std::abs(brute)));
    }
  }
}

TEST(KktBisection, HingeResponseRestsOnTheKinkForAnIntervalOfPrices) {
  const QuadraticBoxCost c{.g = 0.01, .c = 1.0, .x_min = 20.0, .x_max = 100.0,
                           .penalty = {PenaltyKind::kHinge, 2.0}};
  // f'(x_max−) = 2·0.01·100 + 1 = 3 and f'(x_max+) = 5: x = x_max for λ·a ∈ [3, 5].
  EXPECT_DOUBLE_EQ(QuadraticBoxResponse(c, 1.0, 3.0), 100.0);
  EXPECT_DOUBLE_EQ(QuadraticBoxResponse(c, 1.0, 4.0), 100.0);
  EXPECT_DOUBLE_EQ(QuadraticBoxResponse(c, 2.0, 2.5), 100.0);
  EXPECT_DOUBLE_EQ(QuadraticBoxResponse(c, 1.0, 6.0), 150.0);
  // f'(x_min+) = 1.4, f'(x_min−) = −0.6.
  EXPECT_DOUBLE_EQ(QuadraticBoxResponse(c, 1.0, 0.0), 20.0);
  EXPECT_DOUBLE_EQ(QuadraticBoxResponse(c, 1.0, -1.6), -30.0);
  EXPECT_DOUBLE_EQ(QuadraticBoxResponse(c, 1.0, 2.0), 50.0);
}

TEST(KktBisection, ResponseIsNonDecreasingInLambda) {
  for (PenaltyKind kind : {PenaltyKind::kHinge, PenaltyKind::kSquaredHinge}) {
    const QuadraticBoxCost c{.g = 0.02, .c = 2.0, .x_min = 20.0, .x_max = 100.0,
                             .penalty = {kind, 1.5}};
    double previous = -INFINITY;
    for (double lambda = -10.0; lambda <= 20.0; lambda += 0.01) {
      const double x = QuadraticBoxResponse(c, 1.3, lambda);
      EXPECT_GE(x, previous);
      previous = x;
    }
  }
}

TEST(KktBisection, SolvesTwoAgentInstanceByHand) {
  // f_i = x² (g = 1, c = 0), boxes not binding, a = (1, 2), b = 5:
  // 2 x_i = λ a_i  ->  x = (λ/2, λ)  ->  λ/2 + 2λ = 5  ->  λ = 2, x = (1, 2).
  Problem p;
  p.a = Eigen::Vector2d(1.0, 2.0);
  p.b = Eigen::VectorXd::Constant(1, 5.0);
  for (int i = 0; i < 2; ++i)
    p.costs.emplace_back(
        QuadraticBoxCost{.g = 1.0, .c = 0.0, .x_min = -10.0, .x_max = 10.0, .penalty = {}});
  const KktBisectionSolution s = SolveKktBisection(p);
  ASSERT_TRUE(s.ok()) << s.BriefReport();
  EXPECT_NEAR(s.lambda[0], 2.0, 1e-14);
  EXPECT_NEAR(s.x(0, 0), 1.0, 1e-14);
  EXPECT_NEAR(s.x(1, 0), 2.0, 1e-14);
  EXPECT_NEAR(s.f, 5.0, 1e-13);
}

TEST(KktBisection, BalancesEverySlotToMachinePrecision) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const Problem p = PaperInstance(seed, PaperSpec{.slots = 6, .vary_b = true, .random_a = true,
                                                    .participation = 0.7});
    const KktBisectionSolution s = SolveKktBisection(p);
    ASSERT_TRUE(s.ok()) << s.BriefReport();
    EXPECT_LE(BalanceErrorRel(p, s.x), 1e-13);
    EXPECT_LE(s.iterations, 200);
  }
}

TEST(KktBisection, RejectsUnsupportedAndInfeasibleProblems) {
  Problem p = PaperInstance(1, PaperSpec{.agents = 2, .slots = 2});
  p.active = {1, 0, 1, 0};  // slot 1 is empty but b(1) = 2500
  KktBisectionSolution s = SolveKktBisection(p);
  EXPECT_EQ(s.status, KktBisectionStatus::kInfeasible);
  EXPECT_NE(s.message.find("slot 1"), std::string::npos) << s.message;

  p.active.clear();
  p.costs[1] = GridAgentCost{};
  s = SolveKktBisection(p);
  EXPECT_EQ(s.status, KktBisectionStatus::kUnsupportedCost);

  EXPECT_EQ(SolveKktBisection(p, KktBisectionOptions{.max_iterations = 0}).status,
            KktBisectionStatus::kInvalidOptions);
}

}  // namespace
}  // namespace pevsched
