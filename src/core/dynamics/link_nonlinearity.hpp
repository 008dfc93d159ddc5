#pragma once
// ψ for one value, chosen at run time: for per-agent code such as a fleet station, which
// handles a few edges and does not need the simulator's templated loops. Both call the same
// functors, so they compute the same bits.
#include "core/dynamics/dynamics_options.hpp"
#include "core/dynamics/psi.hpp"

namespace pevsched {

class LinkNonlinearity {
 public:
  explicit LinkNonlinearity(const DynamicsOptions& o)
      : kind_(o.kind), accel_{o.mu1, o.mu2, o.mu2_clip}, finite_{o.mu}, saturated_{o.kappa} {}

  double operator()(double u) const {
    switch (kind_) {
      case DynamicsKind::kSign:
      case DynamicsKind::kAdaptiveSign: return SignPsi{}(u);
      case DynamicsKind::kAccelSign: return accel_(u);
      case DynamicsKind::kLinear:
      case DynamicsKind::kAccelLinear: return LinearPsi{}(u);
      case DynamicsKind::kFiniteTime: return finite_(u);
      case DynamicsKind::kSaturated: return saturated_(u);
    }
    return 0.0;
  }

 private:
  DynamicsKind kind_;
  AccelSignPsi accel_;
  FiniteTimePsi finite_;
  SaturatedPsi saturated_;
};

}  // namespace pevsched
