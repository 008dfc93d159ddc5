#include "core/termination/spread_consensus.hpp"

#include <algorithm>

namespace pevsched {

int SpreadWindow(const TerminationOptions& termination, const EdgeSchedule& schedule, const Graph& graph) {
  // Off, nobody reads the window: the diameter of a 10^5-node graph costs tens of seconds.
  if (termination.spread_tolerance <= 0.0) return 1;
  return termination.spread_window > 0 ? termination.spread_window
                                       : std::max(1, schedule.groups() * std::max(graph.Diameter(), 1) + 1);
}

void MergeSpread(const Problem& problem, int self, int peer, const double* peer_hi,
                 const double* peer_lo, double* hi, double* lo) {
  for (int t = 0; t < problem.slots; ++t) {
    if (!problem.IsActive(self, t) || !problem.IsActive(peer, t)) continue;
    hi[t] = std::max(hi[t], peer_hi[t]);
    lo[t] = std::min(lo[t], peer_lo[t]);
  }
}

double AgentSpread(const Problem& problem, int agent, const double* hi, const double* lo) {
  double best = 0.0;
  for (int t = 0; t < problem.slots; ++t)
    if (problem.IsActive(agent, t)) best = std::max(best, hi[t] - lo[t]);
  return best;
}

SpreadConsensus::SpreadConsensus(const Problem& problem, int window)
    : problem_(problem), window_(std::max(window, 1)) {}

double SpreadConsensus::AgentEstimate(int agent) const {
  return AgentSpread(problem_, agent, hi_.row(agent).data(), lo_.row(agent).data());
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
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    if (!schedule.IsActive(static_cast<int>(e), iteration)) continue;
    const int i = graph.edges[e].i, j = graph.edges[e].j;
    MergeSpread(problem_, i, j, hi_prev_.row(j).data(), lo_prev_.row(j).data(), hi_.row(i).data(), lo_.row(i).data());
    MergeSpread(problem_, j, i, hi_prev_.row(i).data(), lo_prev_.row(i).data(), hi_.row(j).data(), lo_.row(j).data());
  }
  return false;
}

}  // namespace pevsched
