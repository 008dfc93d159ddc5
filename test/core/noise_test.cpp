// The counter-based noise draw: a pure function of (seed, receiver, sender, iteration, slot),
// with the right moments and no correlation between neighbouring counters.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/noise/noise_model.hpp"

namespace pevsched {
namespace {

struct Moments {
  double mean = 0, var = 0;
};

template <class F>
Moments Sample(int count, F draw) {
  double s = 0, s2 = 0;
  for (int k = 0; k < count; ++k) {
    const double v = draw(k);
    s += v;
    s2 += v * v;
  }
  const double mean = s / count;
  return {mean, s2 / count - mean * mean};
}

TEST(NoiseDraw, SameInputsSameValue) {
  NoiseModel m(NoiseOptions{NoiseKind::kGaussian, 1.0});
  for (uint32_t r = 0; r < 5; ++r)
    EXPECT_EQ(m.Draw(r, 3, 77, 2), NoiseModel(NoiseOptions{NoiseKind::kGaussian, 1.0}).Draw(r, 3, 77, 2));
}

TEST(NoiseDraw, EachCoordinateChangesTheValue) {
  NoiseModel m(NoiseOptions{NoiseKind::kGaussian, 1.0});
  const double base = m.Draw(1, 2, 3, 4);
  EXPECT_NE(base, m.Draw(2, 2, 3, 4));
  EXPECT_NE(base, m.Draw(1, 3, 3, 4));
  EXPECT_NE(base, m.Draw(1, 2, 4, 4));
  EXPECT_NE(base, m.Draw(1, 2, 3, 5));
  EXPECT_NE(base, m.Draw(2, 1, 3, 4));  // the two directions of a link are independent
  NoiseOptions other{NoiseKind::kGaussian, 1.0};
  other.seed = 2;
  EXPECT_NE(base, NoiseModel(other).Draw(1, 2, 3, 4));
}

TEST(NoiseDraw, GaussianMomentsAndIndependenceOfNeighbouringCounters) {
  NoiseModel m(NoiseOptions{NoiseKind::kGaussian, 2.0});
  constexpr int kN = 200000;
  const Moments mo = Sample(kN, [&](int k) { return m.Draw(0, 1, k, 0); });
  // Standard errors: mean 2/sqrt(N) ~ 0.0045, variance 4*sqrt(2/N) ~ 0.013.
  EXPECT_NEAR(mo.mean, 0.0, 0.025);
  EXPECT_NEAR(mo.var, 4.0, 0.07);
  // Correlation between draws that differ in one counter only: receiver/sender swap, next
  // iteration, next slot. Under independence each is N(0, 1/N): |rho| < 5/sqrt(N) ~ 0.011.
  auto corr = [&](auto other) {
    double sxy = 0;
    for (int k = 0; k < kN; ++k) sxy += m.Draw(0, 1, k, 0) * other(k);
    return sxy / kN / 4.0;
  };
  EXPECT_LT(std::fabs(corr([&](int k) { return m.Draw(1, 0, k, 0); })), 0.011);
  EXPECT_LT(std::fabs(corr([&](int k) { return m.Draw(0, 1, k + 1, 0); })), 0.011);
  EXPECT_LT(std::fabs(corr([&](int k) { return m.Draw(0, 1, k, 1); })), 0.011);
}

TEST(NoiseDraw, GaussianTailsMatchTheNormalDistribution) {
  NoiseModel m(NoiseOptions{NoiseKind::kGaussian, 1.0});
  constexpr int kN = 200000;
  int beyond1 = 0, beyond2 = 0;
  for (int k = 0; k < kN; ++k) {
    const double v = std::fabs(m.Draw(3, 4, k, 7));
    beyond1 += v > 1.0;
    beyond2 += v > 2.0;
  }
  EXPECT_NEAR(beyond1 / double(kN), std::erfc(1.0 / std::sqrt(2.0)), 0.005);
  EXPECT_NEAR(beyond2 / double(kN), std::erfc(2.0 / std::sqrt(2.0)), 0.002);
}

TEST(NoiseDraw, LaplaceUniformAndImpulsiveMoments) {
  constexpr int kN = 200000;
  NoiseOptions lap{NoiseKind::kLaplace};
  lap.laplace_scale = 0.5;
  NoiseModel ml(lap);
  const Moments l = Sample(kN, [&](int k) { return ml.Draw(0, 1, k, 0); });
  EXPECT_NEAR(l.mean, 0.0, 0.01);
  EXPECT_NEAR(l.var, 2 * 0.25, 0.02);
  EXPECT_NEAR(std::sqrt(l.var), lap.StdDev(), 0.02);

  NoiseOptions uni{NoiseKind::kUniform};
  uni.uniform_half_width = 3.0;
  NoiseModel mu(uni);
  const Moments u = Sample(kN, [&](int k) { return mu.Draw(0, 1, k, 0); });
  EXPECT_NEAR(u.var, 9.0 / 3.0, 0.05);
  for (int k = 0; k < 1000; ++k) EXPECT_LE(std::fabs(mu.Draw(2, 1, k, 0)), 3.0);

  NoiseOptions imp{NoiseKind::kImpulsive, 0.1};
  imp.outlier_probability = 0.05;
  imp.outlier_std = 20.0;
  NoiseModel mi(imp);
  int outliers = 0;
  for (int k = 0; k < kN; ++k) outliers += std::fabs(mi.Draw(0, 1, k, 0)) > 1.0;
  // |v| > 1 is essentially impossible for the std-0.1 part, and happens for ~96% of outliers.
  EXPECT_NEAR(outliers / double(kN), 0.05 * std::erfc(1.0 / 20.0 / std::sqrt(2.0)), 0.003);
}

TEST(NoiseDraw, NoneIsZero) {
  NoiseModel m;
  EXPECT_FALSE(m.enabled());
  EXPECT_EQ(m.Draw(1, 2, 3, 4), 0.0);
}

}  // namespace
}  // namespace pevsched
