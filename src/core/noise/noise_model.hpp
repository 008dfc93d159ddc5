#pragma once
// Noise on received gradient values (DESIGN.md §2 "Noise"). The draw is a pure function of
// (seed, receiver, sender, iteration, slot), so the simulator and the fleet add identical noise.
#include <cmath>
#include <cstdint>
#include <string>

#include "core/noise/counter_rng.hpp"

namespace pevsched {

enum class NoiseKind { kNone, kGaussian, kLaplace, kUniform, kImpulsive };
const char* ToString(NoiseKind kind);
bool ParseNoiseKind(const std::string& name, NoiseKind* out);

struct NoiseOptions {
  NoiseKind kind = NoiseKind::kNone;
  // Gaussian: standard deviation (config may state a variance instead; it is converted).
  // Impulsive: std of the ordinary (non-outlier) component.
  double std = 0.0;
  double laplace_scale = 0.0;  // Laplace b: density exp(-|x|/b)/(2b), variance 2b^2
  double uniform_half_width = 0.0;
  double outlier_probability = 0.0;  // impulsive: Bernoulli rate of outliers
  double outlier_std = 0.0;          // impulsive: std of an outlier
  uint64_t seed = 1;

  bool IsValid(std::string* error) const;
  // The noise's standard deviation, for reports.
  double StdDev() const;
};

class NoiseModel {
 public:
  NoiseModel() = default;
  explicit NoiseModel(const NoiseOptions& options) : o_(options) {}

  bool enabled() const { return o_.kind != NoiseKind::kNone; }
  const NoiseOptions& options() const { return o_; }

  // ν on the value that `receiver` got from `sender` at `iteration`, slot `slot`.
  double Draw(uint32_t receiver, uint32_t sender, uint64_t iteration, uint32_t slot) const {
    switch (o_.kind) {
      case NoiseKind::kNone:
        return 0.0;
      case NoiseKind::kGaussian:
        return o_.std * StandardNormal(receiver, sender, iteration, slot, 0);
      case NoiseKind::kLaplace: {
        const double u = Unit(receiver, sender, iteration, slot, 0) - 0.5;
        return -o_.laplace_scale * std::copysign(std::log1p(-2.0 * std::fabs(u)), u);
      }
      case NoiseKind::kUniform:
        return o_.uniform_half_width * (2.0 * Unit(receiver, sender, iteration, slot, 0) - 1.0);
      case NoiseKind::kImpulsive: {
        const bool outlier = Unit(receiver, sender, iteration, slot, 2) < o_.outlier_probability;
        return (outlier ? o_.outlier_std : o_.std) *
               StandardNormal(receiver, sender, iteration, slot, 0);
      }
    }
    return 0.0;
  }

 private:
  double Unit(uint32_t r, uint32_t s, uint64_t k, uint32_t t, uint64_t stream) const {
    return ToOpenUnit(HashCounter(o_.seed, r, s, k, t, stream));
  }
  // Box–Muller on two independent counter draws (streams `stream`, `stream`+1).
  double StandardNormal(uint32_t r, uint32_t s, uint64_t k, uint32_t t, uint64_t stream) const {
    const double u1 = Unit(r, s, k, t, stream);
    const double u2 = Unit(r, s, k, t, stream + 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

  NoiseOptions o_;
};

}  // namespace pevsched
