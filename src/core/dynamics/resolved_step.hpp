#pragma once
// The constants the dynamics actually step with: config's dt, and for accel-linear the
// heavy-ball α and β (tuned from the spectrum unless the config gives them). The simulator and
// every fleet agent resolve them here, so they step alike, and everything downstream (the
// kernel, the reported time, the ε bound, adaptive-sign's first step) reads them from here.
#include <cstdint>

#include "core/dynamics/dynamics_options.hpp"
#include "core/graph/graph.hpp"
#include "core/problem/problem.hpp"

namespace pevsched {

struct ResolvedStep {
  double dt = 0.0;     // the Euler step; for accel-linear only the time one iteration stands for
  double alpha = 0.0;  // accel-linear's step α, in place of dt in the flux (0 for the others)
  double beta = 0.0;   // accel-linear's momentum β (0 for every other dynamics)

  // The time at the start of iteration k.
  double Time(int64_t k) const { return static_cast<double>(k) * dt; }
};

ResolvedStep ResolveStep(const DynamicsOptions& dynamics, const Problem& problem, const Graph& graph);

}  // namespace pevsched
