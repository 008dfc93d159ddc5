#pragma once
// Box penalties h(u): the paper's exact hinge max(u,0), or the smooth squared hinge max(u,0)^2.
#include <algorithm>

namespace pevsched {

enum class PenaltyKind { kHinge, kSquaredHinge };

const char* ToString(PenaltyKind kind);

struct Penalty {
  PenaltyKind kind = PenaltyKind::kHinge;
  double weight = 1.0;  // sigma

  double Value(double u) const {
    const double p = std::max(u, 0.0);
    return kind == PenaltyKind::kHinge ? weight * p : weight * p * p;
  }
  // A subgradient; at the kink of the hinge we take 0, the element of least magnitude.
  double Derivative(double u) const {
    if (u <= 0.0) return 0.0;
    return kind == PenaltyKind::kHinge ? weight : 2.0 * weight * u;
  }
};

}  // namespace pevsched
