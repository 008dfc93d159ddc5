#pragma once
// One agent's local dynamics, without a bus: its row of x and z, its incident edges, what it
// keeps per edge (edge accounting's cumulative counters, adaptive-sign's steps) and the heavy
// ball, every flux by the one rule of edge_update.hpp. A fleet agent
// (fleet/negotiation_agent.hpp) feeds it what it heard; a test feeds it the other agents' rows
// directly and gets AllocationSolver's numbers bit for bit.
//
// One iteration k: ComputeGradient(k) (z goes out), BeginStep(), ComputeFlux(n, k, peer z) for
// every edge it Computes(), in edge accounting ApplyOwnerFlux for the edges the peer owns,
// FinishStep().
#include <cstdint>
#include <vector>

#include "core/dynamics/adaptive_step.hpp"
#include "core/dynamics/allocation_instance.hpp"
#include "core/dynamics/resolved_step.hpp"
#include "core/noise/noise_model.hpp"

namespace pevsched {

struct IncidentEdge {
  int edge = 0;   // index in the graph's edges
  int peer = 0;
  double w = 0.0;
  bool owner = false;  // this agent is the edge's lower-index endpoint
};

class AgentDynamics {
 public:
  // `instance` must outlive it; x starts at its x0 row `self`.
  AgentDynamics(const AllocationInstance& instance, int self);

  const std::vector<IncidentEdge>& edges() const { return edges_; }
  const ResolvedStep& step() const { return step_; }
  bool edge_mode() const { return edge_mode_; }
  // This agent computes edge n's flux from its own view: the owner, or either end in node
  // accounting.
  bool Computes(size_t n) const { return edges_[n].owner || !edge_mode_; }

  // z(k) from x(k), moving the energy multipliers first when iteration k is due.
  void ComputeGradient(int64_t k);
  // Starts an iteration: keeps x(k) for RestorePrevious and takes the momentum.
  void BeginStep();
  // Edge n's flux in iteration k from the own view and the peer's z(k) (length T), if
  // Computes(n); an owner adds it to the edge's cumulative counter. Nothing when the row is
  // null (not heard, peer absent) or the edge inactive in k.
  void ComputeFlux(size_t n, int64_t k, const double* peer_z);
  // Edge accounting, an edge the peer owns: nothing lost since the last flux applied, so
  // iteration k's flux is exactly the owner's `last` row.
  bool InStep(size_t n, int64_t k) const { return applied_through_[n] == k - 1; }
  int64_t applied_through(size_t n) const { return applied_through_[n]; }
  // Applies the owner's flux of `iteration` (newer than applied_through(n)): its `last` row in
  // step, else the difference between its `cumulative` counter and the one applied so far.
  void ApplyOwnerFlux(size_t n, int64_t iteration, bool in_step, const std::vector<double>& last,
                      const std::vector<double>& cumulative);
  // Ends the iteration: every edge's contribution in global edge order (the simulator's order
  // of floating-point operations), then the momentum.
  void FinishStep();
  // The drift stop's result: x goes back to the iterate BeginStep kept.
  void RestorePrevious() { x_ = x_before_; }

  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& z() const { return z_; }
  // The own multipliers (MultiplierCount's layout), as last moved.
  const std::vector<double>& multipliers() const { return multipliers_; }
  // This iteration's flux on edge n (length T), empty if none.
  const std::vector<double>& delta(size_t n) const { return delta_[n]; }
  // Per edge: owner: cumulative flux sent; peer: cumulative flux applied (edge accounting).
  const std::vector<std::vector<double>>& counters() const { return counters_; }

 private:
  const AllocationInstance& in_;
  const int self_;
  const int T_;
  const double inv_a_;
  const bool edge_mode_;
  const ResolvedStep step_;
  const NoiseModel noise_;
  std::vector<IncidentEdge> edges_;
  std::vector<double> mask_;                    // own participation as 0/1, if masked
  std::vector<std::vector<double>> peer_mask_;  // per edge, the peer's
  std::vector<std::vector<double>> counters_;   // per edge, T
  std::vector<int64_t> applied_through_;        // peer edges: last owner iteration applied
  AdaptiveStepState adaptive_;  // adaptive-sign: holder 0 = this agent, cells edge n * T + t
  std::vector<std::vector<double>> delta_;      // this iteration's flux per edge
  std::vector<double> x_, x_prev_, x_before_, z_, momentum_;
  std::vector<double> multipliers_;  // the own cost's (MultiplierCount), from the instance's multipliers0
};

}  // namespace pevsched
