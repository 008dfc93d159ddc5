#include "core/dynamics/dynamics_options.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace pevsched {
namespace {
constexpr DynamicsKind kAllKinds[] = {
    DynamicsKind::kSign,       DynamicsKind::kAccelSign, DynamicsKind::kLinear,
    DynamicsKind::kAccelLinear, DynamicsKind::kFiniteTime, DynamicsKind::kSaturated,
    DynamicsKind::kAdaptiveSign};

// Which kind-specific constants each dynamics reads (resolved_step.cpp, VisitRule in
// edge_update.hpp). accel-linear steps by alpha (derived when 0), not dt: dt only scales
// its reported time.
const std::vector<std::string>& KindKeys(DynamicsKind kind) {
  static const std::vector<std::string> sign{"dt"}, accel_sign{"dt", "mu1", "mu2", "mu2_clip"},
      accel_linear{"alpha", "beta"}, finite_time{"dt", "mu"}, saturated{"dt", "kappa"},
      adaptive{"dt", "step_grow", "step_shrink", "step_min", "step_max"};
  switch (kind) {
    case DynamicsKind::kAccelSign: return accel_sign;
    case DynamicsKind::kAccelLinear: return accel_linear;
    case DynamicsKind::kFiniteTime: return finite_time;
    case DynamicsKind::kSaturated: return saturated;
    case DynamicsKind::kAdaptiveSign: return adaptive;
    case DynamicsKind::kSign:
    case DynamicsKind::kLinear: break;
  }
  return sign;
}

}  // namespace

bool DynamicsReadsKey(DynamicsKind kind, const std::string& key) {
  const auto reads = [&](DynamicsKind k) {
    const auto& keys = KindKeys(k);
    return std::find(keys.begin(), keys.end(), key) != keys.end();
  };
  return reads(kind) || std::none_of(std::begin(kAllKinds), std::end(kAllKinds), reads);
}

std::string KeysReadBy(DynamicsKind kind) {
  std::string out;
  for (const std::string& k : KindKeys(kind)) out += (out.empty() ? "" : ", ") + k;
  return out;
}

const char* ToString(DynamicsKind kind) {
  switch (kind) {
    case DynamicsKind::kSign: return "sign";
    case DynamicsKind::kAccelSign: return "accel-sign";
    case DynamicsKind::kLinear: return "linear";
    case DynamicsKind::kAccelLinear: return "accel-linear";
    case DynamicsKind::kFiniteTime: return "finite-time";
    case DynamicsKind::kSaturated: return "saturated";
    case DynamicsKind::kAdaptiveSign: return "adaptive-sign";
  }
  return "?";
}

bool ParseDynamicsKind(const std::string& name, DynamicsKind* out) {
  for (DynamicsKind k : kAllKinds) {
    if (name == ToString(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

const char* ToString(Accounting mode) { return mode == Accounting::kNode ? "node" : "edge"; }

bool ParseAccounting(const std::string& name, Accounting* out) {
  if (name == "node") *out = Accounting::kNode;
  else if (name == "edge") *out = Accounting::kEdge;
  else return false;
  return true;
}

bool DynamicsOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(dt > 0.0) || !std::isfinite(dt)) return fail("dt must be finite and > 0");
  if (!(mu1 > 0.0 && mu1 < 1.0)) return fail("mu1 must be in (0, 1)");
  if (!(mu2 > 1.0)) return fail("mu2 must be > 1");
  if (!(mu2_clip > 0.0)) return fail("mu2_clip must be > 0");
  if (!(mu > 0.0 && mu < 1.0)) return fail("mu must be in (0, 1)");
  if (!(kappa > 0.0)) return fail("kappa must be > 0");
  if (alpha < 0.0) return fail("alpha must be >= 0 (0 derives it)");
  if (beta >= 1.0) return fail("beta must be < 1 (negative derives it)");
  if (!(step_grow >= 1.0)) return fail("step_grow must be >= 1");
  if (!(step_shrink > 0.0 && step_shrink <= 1.0)) return fail("step_shrink must be in (0, 1]");
  if (!(step_min > 0.0 && step_min <= step_max)) return fail("need 0 < step_min <= step_max");
  if (multiplier_every < 0) return fail("multiplier_every must be >= 0 (0: no multipliers)");
  if (!(multiplier_weight > 0.0) || !std::isfinite(multiplier_weight)) return fail("multiplier_weight must be finite and > 0");
  if (kind == DynamicsKind::kAdaptiveSign && (dt < step_min || dt > step_max))
    return fail("adaptive-sign: dt (the initial step) must lie in [step_min, step_max]");
  return true;
}

}  // namespace pevsched
