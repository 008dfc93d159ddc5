#include "core/noise/noise_model.hpp"

#include <cmath>

namespace pevsched {

double NoiseModel::EdgeStream::StandardNormalSlow(uint32_t slot, uint64_t first_bits) const {
  uint32_t lane = 0;
  return ziggurat::StandardNormal(first_bits, [&] { return Bits(slot, ++lane); });
}

const char* ToString(NoiseKind kind) {
  switch (kind) {
    case NoiseKind::kNone: return "none";
    case NoiseKind::kGaussian: return "gaussian";
    case NoiseKind::kLaplace: return "laplace";
    case NoiseKind::kUniform: return "uniform";
    case NoiseKind::kImpulsive: return "impulsive";
  }
  return "?";
}

bool ParseNoiseKind(const std::string& name, NoiseKind* out) {
  for (NoiseKind k : {NoiseKind::kNone, NoiseKind::kGaussian, NoiseKind::kLaplace,
                      NoiseKind::kUniform, NoiseKind::kImpulsive}) {
    if (name == ToString(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

bool NoiseOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  auto ok = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!ok(std) || !ok(laplace_scale) || !ok(uniform_half_width) || !ok(outlier_std))
    return fail("noise scales must be finite and >= 0");
  if (!(outlier_probability >= 0.0 && outlier_probability <= 1.0))
    return fail("outlier_probability must be in [0, 1]");
  return true;
}

double NoiseOptions::StdDev() const {
  switch (kind) {
    case NoiseKind::kNone: return 0.0;
    case NoiseKind::kGaussian: return std;
    case NoiseKind::kLaplace: return std::sqrt(2.0) * laplace_scale;
    case NoiseKind::kUniform: return uniform_half_width / std::sqrt(3.0);
    case NoiseKind::kImpulsive:
      return std::sqrt((1.0 - outlier_probability) * std * std +
                       outlier_probability * outlier_std * outlier_std);
  }
  return 0.0;
}

}  // namespace pevsched
