#pragma once
// The standard normal by the ziggurat (Marsaglia & Tsang 2000, in the form of Doornik 2005,
// "An improved ziggurat method to generate normal random samples": the layer index and the
// uniform come from disjoint bits, so they are independent). 256 layers of equal area V under
// f(x) = exp(-x²/2): layer 0 is the rectangle [0, r] x [0, f(r)] plus the tail beyond r, layer i
// (1..255) the rectangle [0, X[i]] x [f(X[i]), f(X[i+1])]. A point uniform in a layer that falls
// under f is returned; otherwise the wedge (or the tail) is sampled exactly by rejection. The
// output is an exact sample of N(0, 1) up to the rounding of the tables, like any floating-point
// sampler; ~98.5 % of draws take the fast path (one 64-bit input, two table loads, a compare).
//
// The tables are computed at compile time from r alone, by constexpr arithmetic (no libm), so
// they are the same bits in every binary built from this source.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

#include "core/noise/counter_rng.hpp"

namespace pevsched::ziggurat {

constexpr int kLayers = 256;
// r for 256 layers: the root of the closure condition (the top layer's area equals the others'),
// solved to 25 digits with mpmath; the tables below check the closure to 1e-12.
constexpr double kR = 3.6541528853610088;

namespace cx {
// Elementary functions for building the tables at compile time, accurate to a few ulp.

constexpr double Pow2(int e) {  // 2^e for a normal result
  return std::bit_cast<double>(static_cast<uint64_t>(e + 1023) << 52);
}

constexpr double kLn2Hi = 0x1.62e42fee00000p-1;  // n * kLn2Hi is exact for |n| < 2^11
constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;

constexpr double Exp(double x) {  // for -700 < x < 700
  const double t = x * 1.4426950408889634;
  const int n = static_cast<int>(t < 0.0 ? t - 0.5 : t + 0.5);
  const double r = (x - n * kLn2Hi) - n * kLn2Lo;  // |r| <= ln2/2
  double sum = 1.0;
  for (int k = 27; k >= 1; --k) sum = 1.0 + sum * r / k;
  return sum * Pow2(n);
}

constexpr double Log(double x) {  // for a positive normal x
  const uint64_t bits = std::bit_cast<uint64_t>(x);
  int e = static_cast<int>(bits >> 52) - 1023;
  double m = std::bit_cast<double>((bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL);
  if (m > 1.4142135623730951) {
    m *= 0.5;
    ++e;
  }
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;  // log m = 2 atanh(s), |s| < 0.172
  double series = 0.0;
  for (int k = 25; k >= 1; --k) series = 1.0 / (2 * k + 1) + s2 * series;
  return e * kLn2Hi + (e * kLn2Lo + (2.0 * s + 2.0 * s * s2 * series));
}

constexpr double Sqrt(double x) {  // for a positive normal x
  double y = std::bit_cast<double>((std::bit_cast<uint64_t>(x) >> 1) + 0x1ff8000000000000ULL);
  for (int k = 0; k < 8; ++k) y = 0.5 * (y + x / y);
  return y;
}

// ∫_r^∞ exp(-t²/2) dt = exp(-r²/2) / (r + 1/(r + 2/(r + 3/(r + ...)))) (Laplace's continued
// fraction for Mills' ratio), evaluated from depth 400: at r = 3.65 it has converged long before.
constexpr double UpperTail(double r) {
  double t = r;
  for (int k = 400; k >= 1; --k) t = r + k / t;
  return Exp(-0.5 * r * r) / t;
}

}  // namespace cx

struct Tables {
  // x[i]: the right edge of layer i's rectangle; x[0] = V / f(r) is the base layer's virtual
  // width (the part beyond r stands for the tail); x[256] = 0. f[i] = exp(-x[i]²/2), f[256] = 1.
  std::array<double, kLayers + 1> x{};
  std::array<double, kLayers + 1> f{};
  double v = 0.0;              // the common area of a layer
  double closure_error = 0.0;  // how far the recursion's top missed f(0) = 1
};

constexpr Tables MakeTables() {
  Tables t;
  const double fr = cx::Exp(-0.5 * kR * kR);
  t.v = kR * fr + cx::UpperTail(kR);
  t.x[0] = t.v / fr;
  t.f[0] = 0.0;  // unused: layer 0 has no wedge
  t.x[1] = kR;
  t.f[1] = fr;
  for (int i = 1; i < kLayers - 1; ++i) {
    const double top = t.f[i] + t.v / t.x[i];
    t.x[i + 1] = cx::Sqrt(-2.0 * cx::Log(top));
    t.f[i + 1] = cx::Exp(-0.5 * t.x[i + 1] * t.x[i + 1]);
  }
  t.closure_error = t.f[kLayers - 1] + t.v / t.x[kLayers - 1] - 1.0;
  t.x[kLayers] = 0.0;
  t.f[kLayers] = 1.0;
  return t;
}

inline constexpr Tables kTables = MakeTables();
static_assert(kTables.closure_error < 1e-12 && kTables.closure_error > -1e-12,
              "the 256 layers do not close: kR is not the root");

// The symmetric uniform on (-1, 1) from the top 53 bits: (2m + 1 - 2^53) / 2^53, exact.
constexpr double SymmetricUnit(uint64_t bits) {
  return static_cast<double>(static_cast<int64_t>((bits >> 11) * 2 + 1) - (int64_t{1} << 53)) *
         (1.0 / 9007199254740992.0);
}

// One attempt of the fast path from 64 bits: layer from bits 0..7, the uniform from bits 11..63.
// Returns true with *out set when the point lies in the layer's rectangle part.
inline bool TryRectangle(uint64_t bits, double* out) {
  const unsigned i = static_cast<unsigned>(bits & 0xff);
  const double x = SymmetricUnit(bits) * kTables.x[i];
  *out = x;
  return std::fabs(x) < kTables.x[i + 1];
}

// The whole sampler. `next()` returns the next 64 random bits; the first call's bits are the
// fast path's, later calls serve rejections (wedges, tail), so the sample is a pure function of
// the bit sequence.
template <class NextBits>
double StandardNormal(uint64_t first_bits, NextBits&& next) {
  uint64_t bits = first_bits;
  for (;;) {
    double x;
    if (TryRectangle(bits, &x)) return x;
    const unsigned i = static_cast<unsigned>(bits & 0xff);
    if (i == 0) {
      // The tail beyond r (Marsaglia 1964): x = -ln(U1)/r, y = -ln(U2), accept when 2y > x².
      for (;;) {
        const double e1 = -std::log(ToOpenUnit(next())) / kR;
        const double e2 = -std::log(ToOpenUnit(next()));
        if (2.0 * e2 > e1 * e1) return std::copysign(kR + e1, x);
      }
    }
    // The wedge between f(x[i]) and f(x[i+1]): y uniform in that band, accept under f.
    const double y = kTables.f[i] + ToOpenUnit(next()) * (kTables.f[i + 1] - kTables.f[i]);
    if (y < std::exp(-0.5 * x * x)) return x;
    bits = next();
  }
}

}  // namespace pevsched::ziggurat
