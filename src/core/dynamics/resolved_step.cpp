#include "core/dynamics/resolved_step.hpp"

#include "core/dynamics/accel_linear_tuning.hpp"

namespace pevsched {

ResolvedStep ResolveStep(const DynamicsOptions& dynamics, const Problem& problem, const Graph& graph) {
  ResolvedStep r;
  r.dt = dynamics.dt;
  if (dynamics.kind != DynamicsKind::kAccelLinear) return r;
  HeavyBallTuning tuning;
  if (dynamics.alpha <= 0.0 || dynamics.beta < 0.0) tuning = TuneHeavyBall(problem, graph);
  r.alpha = dynamics.alpha > 0.0 ? dynamics.alpha : tuning.alpha;
  r.beta = dynamics.beta >= 0.0 ? dynamics.beta : tuning.beta;
  return r;
}

}  // namespace pevsched
