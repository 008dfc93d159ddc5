#pragma once
// One agent of the fleet negotiating one horizon over a Bus: a station, or the grid agent.
// Iteration k has two rounds. Round 1: every agent publishes gradient(k) (the grid agent last,
// after hearing every station, with the termination decision for all). Round 2, edge
// accounting: each edge's owner publishes its cumulative flux and the peer applies what it has
// not applied yet. Contributions are applied in global edge order, exactly as the simulator's
// kernel does, so without loss the fleet reproduces pev-sim bit for bit.
#include <cstdint>
#include <string>
#include <vector>

#include "core/dynamics/adaptive_step.hpp"
#include "core/dynamics/link_nonlinearity.hpp"
#include "fleet/fleet_inbox.hpp"
#include "pev/horizon/fleet_horizon.hpp"
#include "transport/bus.hpp"

namespace pevsched {

struct IncidentEdge {
  int edge = 0;   // index in FleetHorizon::graph.edges
  int peer = 0;
  double w = 0.0;
  bool owner = false;  // this agent is the edge's lower-index endpoint
};

struct NegotiationResult {
  std::vector<double> x;  // the result state (length T)
  double f = 0.0;
  int64_t iterations = 0;
  int64_t result_iteration = 0;
  std::string criterion;
  bool grid_heard = true;  // false if the grid agent fell silent (the station gave up)
  // Per incident edge: owner: cumulative flux sent; peer: cumulative flux applied.
  std::vector<IncidentEdge> edges;
  std::vector<std::vector<double>> counters;
  // Grid agent only: F(x_k) as heard (every agent's f in gradient(k)) and seconds since Run().
  std::vector<double> cost_by_iteration, seconds_by_iteration;
};

class NegotiationAgent {
 public:
  NegotiationAgent(const FleetHorizon& horizon, int self, Bus& bus, FleetInbox& inbox,
                   const FleetChannels& channels, const NegotiationOptions& options);

  // `present[i]` says which agents take part (from the start announcement).
  NegotiationResult Run(const std::vector<int8_t>& present);

 private:
  bool IsGrid() const { return self_ == h_.stations; }
  pev::header_t Header(int64_t k, int64_t* seq) const;
  // z(k) from x(k), moving the energy multipliers first when iteration k is due (as the
  // simulator does).
  void ComputeGradient(int64_t k);
  void PublishGradient(int64_t k, int8_t finished, const std::string& criterion);
  // Waits until gradient(k) from every live agent in `from` is in, or the round times out.
  void AwaitGradients(int64_t k, const std::vector<int>& from);
  void AwaitFluxes(int64_t k);
  // The grid agent's termination decision at the start of iteration k (as AllocationSolver).
  int8_t DecideTermination(int64_t k, std::string* criterion, double* heard_cost);
  void UpdateConsensus(int64_t k);
  void Step(int64_t k);
  bool Alive(int agent) const;

  const FleetHorizon& h_;
  const int self_;
  Bus& bus_;
  FleetInbox& inbox_;
  FleetChannels channels_;
  NegotiationOptions options_;
  const int T_;
  const double a_, inv_a_;
  std::vector<double> mask_;  // own participation as 0/1
  std::vector<int> active_;   // own active slots: what lean messages carry
  LinkNonlinearity psi_;
  double step_ = 0.0, beta_ = 0.0;
  int window_ = 1;
  double balance0_ = 0.0;

  std::vector<IncidentEdge> edges_;
  std::vector<std::vector<double>> counters_;    // per incident edge, T
  std::vector<int64_t> applied_through_;         // peer edges: last owner iteration applied
  std::vector<std::vector<double>> step_state_[2];
  std::vector<std::vector<signed char>> sign_state_[2];
  std::vector<int8_t> present_;

  std::vector<double> x_, x_prev_, x_before_, z_, hi_, lo_;
  std::vector<double> multipliers_;  // one per energy target of the own cost
  int64_t seq_gradient_ = 0, seq_flux_ = 0;
  int64_t last_grid_iteration_ = -1;
};

}  // namespace pevsched
