#include "core/dynamics/resolved_step.hpp"

#include "core/dynamics/accel_linear_tuning.hpp"

namespace pevsched {

ResolvedStep ResolveStep(const DynamicsOptions& o, const Problem& problem, const Graph& graph) {
  ResolvedStep r{o.dt, 0.0};
  if (o.kind != DynamicsKind::kAccelLinear) return r;
  HeavyBallTuning tuning;
  if (o.alpha <= 0.0 || o.beta < 0.0) tuning = TuneHeavyBall(problem, graph);
  r.step = o.alpha > 0.0 ? o.alpha : tuning.alpha;
  r.beta = o.beta >= 0.0 ? o.beta : tuning.beta;
  return r;
}

}  // namespace pevsched
