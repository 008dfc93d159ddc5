#pragma once
// The step the dynamics actually take: dt, or for accel-linear the heavy-ball α and β (tuned
// from the spectrum unless the config gives them). The simulator and every fleet agent resolve
// it here, so they step alike.
#include "core/dynamics/dynamics_options.hpp"
#include "core/graph/graph.hpp"
#include "core/problem/problem.hpp"

namespace pevsched {

struct ResolvedStep {
  double step = 0.0;  // the Euler step: dt, or accel-linear's α
  double beta = 0.0;  // the heavy-ball momentum (0 for every other dynamics)
};

ResolvedStep ResolveStep(const DynamicsOptions& dynamics, const Problem& problem, const Graph& graph);

}  // namespace pevsched
