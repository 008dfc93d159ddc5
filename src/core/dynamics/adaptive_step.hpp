#pragma once
// adaptive-sign: sgn(Δ) with an Rprop-style step per (edge, slot, holder). The step grows by
// `grow` while the sign repeats and shrinks by `shrink` on a flip, within [step_min, step_max].
// In edge accounting the owner holds the one step, so both ends apply the same flux and the
// balance stays exact; in node accounting each end adapts its own step from its own view.
// The loop over edges, noise and slots is the one in edge_update.hpp; this is the state and
// the per-slot rule.
#include <algorithm>
#include <vector>

#include "core/dynamics/dynamics_options.hpp"
#include "core/dynamics/psi.hpp"

namespace pevsched {

// Every holder starts from step dt (ResolvedStep::dt) and no last sign.
struct AdaptiveStepState {
  // [holder][edge * T + t]. The simulator: holder 0 is the owner (i), holder 1 the other end
  // (node mode). A fleet agent (AgentDynamics): holder 0 is itself, over its incident edges.
  std::vector<double> step[2];
  std::vector<signed char> last_sign[2];

  void Reset(size_t edges, int slots, double dt, bool both_ends) {
    for (int h = 0; h < (both_ends ? 2 : 1); ++h) {
      step[h].assign(edges * slots, dt);
      last_sign[h].assign(edges * slots, 0);
    }
  }
};

// One step of the rule; returns the step to use now.
inline double AdaptStep(const DynamicsOptions& o, double sign, double* step, signed char* last) {
  const double agree = sign * (*last);
  if (agree > 0.0) *step = std::min(*step * o.step_grow, o.step_max);
  else if (agree < 0.0) *step = std::max(*step * o.step_shrink, o.step_min);
  *last = static_cast<signed char>(sign);
  return *step;
}

}  // namespace pevsched
