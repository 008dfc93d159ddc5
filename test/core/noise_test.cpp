// The counter-based noise draw: a pure function of (seed, receiver, sender, iteration, slot),
// the per-edge stream and the per-slot Draw agree bit for bit, and each kind is a sample of its
// stated distribution. The distributions are checked against their exact CDFs (std::erfc, exp),
// computed here, not against values taken from the implementation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

#include "core/noise/noise_model.hpp"

namespace pevsched {
namespace {

constexpr NoiseKind kKinds[] = {NoiseKind::kGaussian, NoiseKind::kLaplace, NoiseKind::kUniform,
                                NoiseKind::kImpulsive};

NoiseOptions Options(NoiseKind kind, uint64_t seed = 1) {
  NoiseOptions o{kind, 0.7};
  o.laplace_scale = 0.5;
  o.uniform_half_width = 3.0;
  o.outlier_probability = 0.05;
  o.outlier_std = 20.0;
  o.seed = seed;
  return o;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// N draws spread over many streams and slots, as the kernel takes them: receiver, sender,
// iteration and slot all vary.
std::vector<double> Draws(const NoiseModel& m, int count) {
  std::vector<double> v(count);
  for (int n = 0; n < count; ++n) {
    const uint32_t t = n % 96, e = n / 96;
    v[n] = m.Draw(e % 1009, 1 + e % 13 + e / 1009 % 7, e / 9000, t);
  }
  return v;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}
double CentralMoment(const std::vector<double>& v, int power) {
  const double mean = Mean(v);
  double s = 0;
  for (double x : v) s += std::pow(x - mean, power);
  return s / v.size();
}

// sup_x |F_N(x) - F(x)| over the sorted sample.
double KolmogorovSmirnov(std::vector<double> v, const std::function<double(double)>& cdf) {
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  double d = 0.0;
  for (size_t k = 0; k < v.size(); ++k) {
    const double f = cdf(v[k]);
    d = std::max({d, (k + 1) / n - f, f - k / n});
  }
  return d;
}
// Under the null hypothesis P(sqrt(N) D > 1.95) ~ 0.001 (Kolmogorov's limit law). A sample of
// the wrong distribution misses by much more: Laplace against Gaussian of the same variance
// has D ~ 0.04, i.e. sqrt(N) D ~ 40 at N = 1e6.
constexpr double kKsCritical = 1.95;

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Values pinned from an independent implementation, Python 3 written from the definitions in
// counter_rng.hpp and ziggurat.hpp (its tables from math.exp/log/sqrt and math.erfc, not from
// this code's constexpr ones, so the Gaussian values agree to a few ulp, not to the bit):
//
//   M = (1 << 64) - 1
//   def mix(z):                                   # SplitMix64's finaliser
//       z = (z + 0x9e3779b97f4a7c15) & M
//       z = ((z ^ (z >> 30)) * 0xbf58476d1ce4e5b9) & M
//       z = ((z ^ (z >> 27)) * 0x94d049bb133111eb) & M
//       return z ^ (z >> 31)
//   def key(seed, r, s, k):
//       h = mix(seed ^ 0xbb67ae8584caa73b)
//       for v in (r, s, k): h = mix(h ^ v)
//       return h
//   def bits(key, slot, lane): return mix((key + ((lane << 32 | slot) * 0x9e3779b97f4a7c15)) & M)
//   def unit(b): return ((b >> 11) + 0.5) / 2**53
//   R = 3.6541528853610088; fr = math.exp(-R*R/2)
//   V = R*fr + math.sqrt(math.pi/2) * math.erfc(R/math.sqrt(2))
//   X = [V/fr, R] + [0.0]*255; F = [0.0, fr] + [0.0]*255
//   for i in range(1, 255):
//       X[i+1] = math.sqrt(-2*math.log(F[i] + V/X[i])); F[i+1] = math.exp(-X[i+1]**2/2)
//   X[256], F[256] = 0.0, 1.0
//   def normal(key, slot):                        # Doornik's ziggurat, lanes 0, 1, 2, ...
//       lane = 0; b = bits(key, slot, 0)
//       def nxt():
//           nonlocal lane; lane += 1; return bits(key, slot, lane)
//       while True:
//           i = b & 0xff; x = ((((b >> 11)*2 + 1) - 2**53) / 2**53) * X[i]
//           if abs(x) < X[i+1]: return x
//           if i == 0:
//               while True:
//                   e1 = -math.log(unit(nxt()))/R; e2 = -math.log(unit(nxt()))
//                   if 2*e2 > e1*e1: return math.copysign(R + e1, x)
//           if F[i] + unit(nxt())*(F[i+1] - F[i]) < math.exp(-x*x/2): return x
//           b = nxt()
//
// normal(key(seed, r, s, k), t) is Draw(r, s, k, t) at std 1; the uniform of half-width w is
// w*(2*unit(bits(key, t, 0)) - 1), the Laplace of scale b is -b*copysign(log1p(-2|u|), u) with
// u = unit(bits(key, t, 0)) - 0.5. A change to the mixing, the stream layout or the sampler
// moves these values by far more than the tolerance.
TEST(NoiseDraw, PinnedValuesOfAnIndependentReference) {
  EXPECT_EQ(Mix64(0), 0xe220a8397b1dcdafULL);  // SplitMix64's first output from seed 0
  EXPECT_EQ(CounterStreamKey(1, 0, 1, 0), 0xfe14bd5aebe3e094ULL);
  struct Pin {
    uint64_t seed;
    uint32_t r, s;
    uint64_t k;
    uint32_t t;
    double value;
  };
  // The last two of seed 7 take the wedge and the tail (rejections on lanes 1, 2, ...).
  const Pin gaussian[] = {{1, 0, 1, 0, 0, -0.7154093070071178},
                          {1, 3, 7, 42, 5, -0.11831359021209194},
                          {1, 12, 11, 1000, 95, -0.7242678478315847},
                          {1, 39, 40, 2999, 17, -0.47402921117144853},
                          {1, 4294967295u, 4294967294u, (uint64_t{1} << 40) + 3, 4000000000u, 0.19397278997054876},
                          {7, 2, 5, 9, 122, 0.3394460484962961},
                          {7, 2, 5, 9, 445, -3.945463081828727}};
  for (const Pin& p : gaussian) {
    NoiseOptions o{NoiseKind::kGaussian, 1.0};
    o.seed = p.seed;
    EXPECT_NEAR(NoiseModel(o).Draw(p.r, p.s, p.k, p.t), p.value, 1e-13 * std::fabs(p.value))
        << p.seed << " " << p.r << " " << p.s << " " << p.k << " " << p.t;
  }
  NoiseOptions uniform{NoiseKind::kUniform, 0.0};
  uniform.uniform_half_width = 3.0;
  const NoiseModel u(uniform);
  EXPECT_EQ(u.Draw(3, 7, 42, 0), 1.293109795912855);  // exact: no table, no libm
  EXPECT_EQ(u.Draw(3, 7, 42, 5), -0.23638076370299432);
  EXPECT_EQ(u.Draw(3, 7, 42, 96), -1.7748900603341835);
  NoiseOptions laplace{NoiseKind::kLaplace, 0.0};
  laplace.laplace_scale = 0.5;
  EXPECT_NEAR(NoiseModel(laplace).Draw(3, 7, 42, 5), 0.04103557523301949, 1e-15);
}

TEST(NoiseDraw, DrawIsTheEdgeStreamsDrawForRandomTuples) {
  // Draw(r, s, k, t) (the fleet, slot by slot) against Stream(r, s, k).Draw(t) and Fill (the
  // simulator, per edge), on random tuples over the whole range of each coordinate.
  std::mt19937_64 rng(2024);
  for (NoiseKind kind : kKinds) {
    const NoiseModel m(Options(kind, rng()));
    for (int n = 0; n < 20000; ++n) {
      const uint32_t r = static_cast<uint32_t>(rng()), s = static_cast<uint32_t>(rng());
      const uint64_t k = n % 2 ? rng() : rng() % 5000;
      const uint32_t t0 = static_cast<uint32_t>(n % 3 ? rng() % 1000 : rng());
      const NoiseModel::EdgeStream stream = m.Stream(r, s, k);
      double filled[7];
      stream.Fill(t0, 7, filled);
      for (uint32_t c = 0; c < 7; ++c) {
        const double d = m.Draw(r, s, k, t0 + c);
        ASSERT_TRUE(SameBits(d, stream.Draw(t0 + c)))
            << ToString(kind) << " " << r << " " << s << " " << k << " " << t0 + c;
        ASSERT_TRUE(SameBits(d, filled[c])) << ToString(kind);
        ASSERT_TRUE(std::isfinite(d));
      }
    }
  }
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

TEST(NoiseDraw, DistinctTuplesGiveDistinctDraws) {
  // 1e6 tuples on a grid (10 receivers x 10 senders x 100 iterations x 100 slots): no two
  // draws coincide. With ~53 random bits per draw a coincidence would have probability ~1e-4.
  for (NoiseKind kind : {NoiseKind::kGaussian, NoiseKind::kUniform}) {
    const NoiseModel m(Options(kind));
    std::vector<double> v;
    v.reserve(1000000);
    for (uint32_t r = 0; r < 10; ++r)
      for (uint32_t s = 0; s < 10; ++s)
        for (uint64_t k = 0; k < 100; ++k)
          for (uint32_t t = 0; t < 100; ++t) v.push_back(m.Draw(r, s, k, t));
    std::sort(v.begin(), v.end());
    EXPECT_EQ(std::adjacent_find(v.begin(), v.end()), v.end()) << ToString(kind);
  }
}

TEST(NoiseDraw, GaussianMomentsAndKolmogorovSmirnov) {
  const double sigma = 2.0;
  const NoiseModel m(NoiseOptions{NoiseKind::kGaussian, sigma});
  constexpr int kN = 1000000;
  const std::vector<double> v = Draws(m, kN);
  // Standard errors at N = 1e6: mean 2e-3, variance 4 sqrt(2/N) = 5.7e-3, fourth moment
  // 16 sqrt(96/N) = 0.16 (E x^4 = 3 sigma^4 = 48, Var x^4 = 96 sigma^8). Five of them each.
  EXPECT_NEAR(Mean(v), 0.0, 0.01);
  EXPECT_NEAR(CentralMoment(v, 2), sigma * sigma, 0.029);
  EXPECT_NEAR(CentralMoment(v, 4), 3 * std::pow(sigma, 4), 0.8);
  const double d = KolmogorovSmirnov(v, [&](double x) { return NormalCdf(x / sigma); });
  EXPECT_LT(d * std::sqrt(double(kN)), kKsCritical) << "D = " << d;
}

TEST(NoiseDraw, GaussianBinnedFrequenciesMatchTheNormal) {
  // Chi-square on 72 bins of width 0.1 over [-3.6, 3.6] and the two tails beyond, exact bin
  // probabilities from erfc: local defects (a layer's wedge, the tail) show here more than in
  // KS. 73 degrees of freedom: mean 73, sd 12; the bound is mean + 5 sd.
  const NoiseModel m(NoiseOptions{NoiseKind::kGaussian, 1.0});
  constexpr int kN = 4000000;
  const std::vector<double> v = Draws(m, kN);
  std::vector<double> edges{-INFINITY};
  for (int b = -36; b <= 36; ++b) edges.push_back(b / 10.0);
  edges.push_back(INFINITY);
  std::vector<int64_t> count(edges.size() - 1, 0);
  for (double x : v) ++count[std::upper_bound(edges.begin(), edges.end(), x) - edges.begin() - 1];
  double chi2 = 0.0;
  for (size_t b = 0; b + 1 < edges.size(); ++b) {
    const double p = NormalCdf(edges[b + 1]) - NormalCdf(edges[b]);
    const double expected = kN * p;
    chi2 += (count[b] - expected) * (count[b] - expected) / expected;
  }
  EXPECT_LT(chi2, 73 + 5 * 12.1);
}

TEST(NoiseDraw, ZigguratTailIsPopulatedAtTheNormalRate) {
  // Beyond r (3.654 for 256 layers) every sample comes from the ziggurat's tail algorithm.
  // Its rate must be P(|Z| > r) = erfc(r/sqrt 2) ~ 2.58e-4, and the samples beyond r must
  // follow the conditional law P(|Z| > x | |Z| > r) = erfc(x/sqrt 2) / erfc(r/sqrt 2).
  const double r = ziggurat::kR;
  const NoiseModel m(NoiseOptions{NoiseKind::kGaussian, 1.0});
  constexpr int kN = 8000000;
  std::vector<double> tail;
  int positive = 0, beyond_45 = 0;
  for (int n = 0; n < kN; ++n) {
    const double x = m.Draw(n % 4999, n % 4999 + 1, n / 4999, n % 96);
    if (std::fabs(x) > r) {
      tail.push_back(std::fabs(x));
      positive += x > 0;
      beyond_45 += std::fabs(x) > 4.5;
    }
  }
  const double p_tail = std::erfc(r / std::sqrt(2.0));
  const double expected = kN * p_tail;  // ~2064; Poisson sd ~45
  EXPECT_NEAR(static_cast<double>(tail.size()), expected, 5 * std::sqrt(expected));
  EXPECT_NEAR(positive, tail.size() / 2.0, 5 * std::sqrt(tail.size() / 4.0));
  const double expected_45 = kN * std::erfc(4.5 / std::sqrt(2.0));  // ~54
  EXPECT_NEAR(beyond_45, expected_45, 5 * std::sqrt(expected_45));
  const double d = KolmogorovSmirnov(
      tail, [&](double x) { return 1.0 - std::erfc(x / std::sqrt(2.0)) / p_tail; });
  EXPECT_LT(d * std::sqrt(double(tail.size())), kKsCritical) << "D = " << d;
}

TEST(Ziggurat, TheTailAlgorithmSamplesTheConditionalTail) {
  // The tail alone, with enough samples to see its shape: first bits in layer 0 (bits 0..7
  // zero) with u ~ 1 (bits 11..63 set), so |u| x[0] > r and every sample comes from the tail
  // rejection on the following bits. Against the exact P(Z <= x | Z > r); dropping the
  // rejection step (r + Exp(r)) gives sqrt(N) D ~ 17 here.
  const double r = ziggurat::kR;
  const double p_tail = std::erfc(r / std::sqrt(2.0));
  constexpr int kN = 200000;
  uint64_t counter = 0;
  auto next = [&] { return CounterStreamBits(12345, counter++); };
  std::vector<double> v(kN);
  for (double& x : v) {
    x = ziggurat::StandardNormal(~uint64_t{0xff}, next);
    ASSERT_GT(x, r);
  }
  const double d = KolmogorovSmirnov(
      v, [&](double x) { return 1.0 - std::erfc(x / std::sqrt(2.0)) / p_tail; });
  EXPECT_LT(d * std::sqrt(double(kN)), kKsCritical) << "D = " << d;
  // The same bits with u ~ -1 give the mirror image.
  counter = 0;
  EXPECT_EQ(ziggurat::StandardNormal(uint64_t{0x700}, next), -v[0]);
}

TEST(NoiseDraw, GaussianIndependenceOfNeighbouringCounters) {
  NoiseModel m(NoiseOptions{NoiseKind::kGaussian, 2.0});
  constexpr int kN = 200000;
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
  // Along one stream too: slot t against slot t + 1 of the same (receiver, sender, iteration).
  double sxy = 0;
  for (int k = 0; k < kN; ++k) {
    const NoiseModel::EdgeStream s = m.Stream(5, 6, k / 95);
    sxy += s.Draw(k % 95) * s.Draw(k % 95 + 1);
  }
  EXPECT_LT(std::fabs(sxy / kN / 4.0), 0.011);
}

TEST(NoiseDraw, LaplaceMomentsAndKolmogorovSmirnov) {
  NoiseOptions lap{NoiseKind::kLaplace};
  lap.laplace_scale = 0.5;
  const NoiseModel m(lap);
  constexpr int kN = 1000000;
  const std::vector<double> v = Draws(m, kN);
  // Variance 2b^2 = 0.5; Var x^2 = E x^4 - (E x^2)^2 = 24 b^4 - 4 b^4 = 1.25: se 1.1e-3.
  EXPECT_NEAR(Mean(v), 0.0, 0.004);
  EXPECT_NEAR(CentralMoment(v, 2), 2 * 0.25, 0.006);
  EXPECT_NEAR(std::sqrt(CentralMoment(v, 2)), lap.StdDev(), 0.006);
  const double b = lap.laplace_scale;
  const double d = KolmogorovSmirnov(
      v, [&](double x) { return x < 0 ? 0.5 * std::exp(x / b) : 1.0 - 0.5 * std::exp(-x / b); });
  EXPECT_LT(d * std::sqrt(double(kN)), kKsCritical) << "D = " << d;
}

TEST(NoiseDraw, UniformMomentsBoundsAndKolmogorovSmirnov) {
  NoiseOptions uni{NoiseKind::kUniform};
  uni.uniform_half_width = 3.0;
  const NoiseModel m(uni);
  constexpr int kN = 1000000;
  const std::vector<double> v = Draws(m, kN);
  // Variance h^2/3 = 3; Var x^2 = h^4/5 - h^4/9 = 7.2: se 2.7e-3.
  EXPECT_NEAR(Mean(v), 0.0, 0.009);
  EXPECT_NEAR(CentralMoment(v, 2), 9.0 / 3.0, 0.014);
  for (double x : v) ASSERT_LT(std::fabs(x), 3.0);
  const double d = KolmogorovSmirnov(v, [](double x) { return (x + 3.0) / 6.0; });
  EXPECT_LT(d * std::sqrt(double(kN)), kKsCritical) << "D = " << d;
}

TEST(NoiseDraw, ImpulsiveVarianceOutlierRateAndKolmogorovSmirnov) {
  NoiseOptions imp{NoiseKind::kImpulsive, 0.1};
  imp.outlier_probability = 0.05;
  imp.outlier_std = 20.0;
  const NoiseModel m(imp);
  constexpr int kN = 1000000;
  const std::vector<double> v = Draws(m, kN);
  // Variance (1-p) s^2 + p so^2 = 20.0095. Var x^2 = 3 ((1-p) s^4 + p so^4) - var^2 ~ 23600:
  // se 0.154; five of them.
  EXPECT_NEAR(CentralMoment(v, 2), imp.StdDev() * imp.StdDev(), 0.77);
  EXPECT_NEAR(imp.StdDev() * imp.StdDev(), 0.95 * 0.01 + 0.05 * 400.0, 1e-12);
  int outliers = 0;
  for (double x : v) outliers += std::fabs(x) > 1.0;
  // |x| > 1 is essentially impossible for the std-0.1 part, and happens for ~96% of outliers.
  const double p_out = 0.05 * std::erfc(1.0 / 20.0 / std::sqrt(2.0));
  EXPECT_NEAR(outliers / double(kN), p_out, 5 * std::sqrt(p_out / kN));
  const double d = KolmogorovSmirnov(
      v, [&](double x) { return 0.95 * NormalCdf(x / 0.1) + 0.05 * NormalCdf(x / 20.0); });
  EXPECT_LT(d * std::sqrt(double(kN)), kKsCritical) << "D = " << d;
}

TEST(NoiseDraw, NoneIsZero) {
  NoiseModel m;
  EXPECT_FALSE(m.enabled());
  EXPECT_EQ(m.Draw(1, 2, 3, 4), 0.0);
  EXPECT_EQ(m.Stream(1, 2, 3).Draw(4), 0.0);
  double out[3] = {1, 1, 1};
  m.Stream(1, 2, 3).Fill(0, 3, out);
  EXPECT_EQ(out[0] + out[1] + out[2], 0.0);
}

}  // namespace
}  // namespace pevsched
