#include "core/termination/spread_consensus.hpp"

#include <algorithm>

namespace pevsched {

SpreadConsensus::SpreadConsensus(const Problem& problem, int window)
    : problem_(problem), window_(std::max(window, 1)) {}

double SpreadConsensus::AgentEstimate(int agent) const {
  double best = 0.0;
  for (int t = 0; t < problem_.slots; ++t)
    if (problem_.IsActive(agent, t)) best = std::max(best, hi_(agent, t) - lo_(agent, t));
  return best;
}

bool SpreadConsensus::Update(int64_t iteration, const AgentMatrix& z, const Graph& graph,
                             const EdgeSchedule& schedule, double* estimate) {
  const bool window_end = iteration > 0 && iteration % window_ == 0;
  if (window_end) {
    double worst = 0.0;
    for (int i = 0; i < problem_.agents(); ++i) worst = std::max(worst, AgentEstimate(i));
    *estimate = worst;
  }
  if (iteration % window_ == 0) {  // restart from the agents' own values
    hi_ = z;
    lo_ = z;
    return window_end;
  }
  // Messages carry the previous iteration's hi/lo: a synchronous round.
  hi_prev_ = hi_;
  lo_prev_ = lo_;
  const int T = problem_.slots;
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    if (!schedule.IsActive(static_cast<int>(e), iteration)) continue;
    const int i = graph.edges[e].i, j = graph.edges[e].j;
    for (int t = 0; t < T; ++t) {
      if (!problem_.IsActive(i, t) || !problem_.IsActive(j, t)) continue;
      hi_(i, t) = std::max(hi_(i, t), hi_prev_(j, t));
      hi_(j, t) = std::max(hi_(j, t), hi_prev_(i, t));
      lo_(i, t) = std::min(lo_(i, t), lo_prev_(j, t));
      lo_(j, t) = std::min(lo_(j, t), lo_prev_(i, t));
    }
  }
  return false;
}

}  // namespace pevsched
