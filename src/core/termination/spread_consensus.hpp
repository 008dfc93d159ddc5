#pragma once
// Neighbour-only max/min consensus on z, per slot, restarted every `window` iterations. At the
// end of a window every agent knows max_i z_i - min_i z_i as it was at the window's start, as
// long as the window covers the graph's diameter (times B for a switching graph).
#include <cstdint>
#include <vector>

#include "core/graph/edge_schedule.hpp"
#include "core/problem/problem.hpp"
#include "core/termination/termination.hpp"

namespace pevsched {

// The window: the config's spread_window, or B·diameter + 1; 1 (no diameter computed) when the
// spread criterion is off (spread_tolerance <= 0), since then no window is ever read.
int SpreadWindow(const TerminationOptions& termination, const EdgeSchedule& schedule, const Graph& graph);

// One agent's side of a round on one active edge: take the neighbour's previous max and min on
// the slots where both take part.
void MergeSpread(const Problem& problem, int self, int peer, const double* peer_hi,
                 const double* peer_lo, double* hi, double* lo);

// One agent's belief: max over its active slots of hi − lo.
double AgentSpread(const Problem& problem, int agent, const double* hi, const double* lo);

class SpreadConsensus {
 public:
  SpreadConsensus(const Problem& problem, int window);

  // Call once per iteration k with z(k), before the dynamics step. Returns true at the end of
  // a window, with *estimate the largest spread any agent believes in.
  bool Update(int64_t iteration, const AgentMatrix& z, const Graph& graph,
              const EdgeSchedule& schedule, double* estimate);

  // One agent's current estimate: max over its active slots of hi - lo.
  double AgentEstimate(int agent) const;
  int window() const { return window_; }

 private:
  const Problem& problem_;
  int window_;
  AgentMatrix hi_, lo_, hi_prev_, lo_prev_;
};

}  // namespace pevsched
