#pragma once
// One agent of the fleet negotiating one horizon over a Bus: a station, or the grid agent.
// Iteration k has two rounds. Round 1: every agent publishes gradient(k) (the grid agent last,
// after hearing every station, with the termination decision for all). Round 2, edge
// accounting: each edge's owner publishes its cumulative flux and the peer applies what it has
// not applied yet. Contributions are applied in global edge order, exactly as the simulator's
// kernel does, so without loss the fleet reproduces pev-sim bit for bit.
//
// The agent is the round logistics (what is sent and heard, waits, repeats, copies); the local
// dynamics are its AgentDynamics (core/dynamics/agent_dynamics.hpp), which knows no bus. The
// waits are in negotiation_waits.cpp.
//
// Loss and liveness (docs/fleet.md "Fleet (one horizon over LCM)"): while it waits, an agent repeats its messages of the
// last two iterations (RepeatDelay decides when); receivers keep the first copy, so repeats
// change nothing without loss, and a round still only goes on without a message after the full
// round timeout. An agent is silent only after this process has listened for the whole limit:
// a poll that returns far too late (SIGSTOP, starvation) restarts the clocks. A station that
// finds the grid ahead of it jumps to the grid's iteration: skipped iterations are iterations
// in which its edges were inactive, and the cumulative edge counters keep the balance exact.
#include <chrono>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "core/dynamics/agent_dynamics.hpp"
#include "fleet/fleet_inbox.hpp"
#include "fleet/fleet_publisher.hpp"
#include "fleet/repeat_delay.hpp"
#include "charging/horizon/fleet_horizon.hpp"
#include "transport/bus.hpp"

namespace pevsched {

struct NegotiationResult {
  std::vector<double> x;  // the result state (length T)
  double f = 0.0;
  int64_t iterations = 0;
  int64_t result_iteration = 0;
  std::string criterion;
  ResolvedStep step;       // the dynamics' dt (and accel-linear's α, β), as stepped with
  bool grid_heard = true;  // false if the grid agent fell silent (the station gave up)
  int64_t skipped = 0;     // iterations a lagging station jumped over to rejoin the grid
  int stalls = 0;          // polls that returned far too late (this process was stopped)
  int64_t repeats = 0;     // times it repeated its latest messages while waiting
  // Rounds (gradient or flux) that went on without a message still expected, at the round
  // timeout: an edge absent for that iteration. 0 in a loss-free fleet, else it left pev-sim.
  int64_t timed_out_rounds = 0;
  // Per incident edge: owner: cumulative flux sent; peer: cumulative flux applied.
  std::vector<IncidentEdge> edges;
  std::vector<std::vector<double>> counters;
  // Grid agent only: F(x_k) as heard (every agent's f in gradient(k)) and seconds since Run().
  std::vector<double> cost_by_iteration, seconds_by_iteration;
};

class NegotiationAgent {
 public:
  // Publishes through `publisher` (its header stamps and sequence numbers), listens on `bus`.
  NegotiationAgent(const FleetHorizon& horizon, int self, Bus& bus, FleetInbox& inbox, FleetPublisher& publisher,
                   const FleetChannels& channels, const NegotiationOptions& options);
  NegotiationAgent(const NegotiationAgent&) = delete;  // its views below alias its own dyn_
  NegotiationAgent& operator=(const NegotiationAgent&) = delete;

  // `present[i]` says which agents take part (from the start announcement).
  NegotiationResult Run(const std::vector<int8_t>& present);
  // Publishes again (new seq) the messages of the last two iterations: the grid calls it after
  // Run() so stations that missed its final decision hear it.
  void RepeatOwn();

 private:
  using Clock = std::chrono::steady_clock;
  bool IsGrid() const { return self_ == h_.stations; }
  void PublishGradient(int64_t k, int8_t finished, const std::string& criterion);
  // Waits until gradient(k) from every live agent in `from` is in, or the round times out.
  void AwaitGradients(int64_t k, const std::vector<int>& from);
  void AwaitFluxes(int64_t k);
  // Handles the bus until `next_deadline(&complete)` returns nothing, repeating own messages
  // when due; a wait that ends complete (nothing missing) is a response time for `delay`.
  template <class NextDeadline>
  void Listen(RepeatDelay& delay, NextDeadline next_deadline);
  // Handles the bus for up to `wait`; a stall (see NegotiationOptions::stall_ms) restarts the
  // silence clocks, then drains what queued up meanwhile.
  void Poll(Clock::duration wait);
  // The grid agent only: every NegotiationOptions::heartbeat_ms, its newest gradient again.
  void Heartbeat();
  int Copies() const;
  // The newest iteration heard from `sender` on gradients (flux = false) or fluxes, -1 if none.
  int64_t Newest(int sender, bool flux) const;
  // `sender` is so far past iteration k that its repeats no longer carry k's message.
  bool MovedPast(int sender, int64_t k, bool flux) const;
  // The grid agent's termination decision at the start of iteration k (as AllocationSolver).
  int8_t DecideTermination(int64_t k, std::string* criterion, double* heard_cost);
  // A station's decision after round 1 of iteration k: the grid's, or the grid finished, the
  // iteration budget, the grid silent (then *grid_heard = false).
  int8_t HearGridDecision(int64_t k, std::string* criterion, bool* grid_heard);
  void UpdateConsensus(int64_t k);
  // Iteration k's step: the fluxes this agent computes go out (edge accounting), the owners'
  // come in, and dyn_ applies them.
  void Step(int64_t k);
  // Edge accounting, after AwaitFluxes(k): each owner's flux as heard, to dyn_.
  void ApplyOwnerFluxes(int64_t k);
  bool Alive(int agent) const;

  const FleetHorizon& h_;
  const int self_;
  Bus& bus_;
  FleetInbox& inbox_;
  FleetPublisher& publisher_;
  FleetChannels channels_;
  NegotiationOptions options_;
  const int T_;
  std::vector<int> active_;   // own active slots: what lean messages carry
  int window_ = 1;
  double balance0_ = 0.0;

  // The local dynamics, and read-only views of its state (references to dyn_'s members, which
  // live as long as it).
  AgentDynamics dyn_;
  const std::vector<IncidentEdge>& edges_ = dyn_.edges();
  const std::vector<std::vector<double>>& counters_ = dyn_.counters();  // per incident edge, T
  const std::vector<double>& x_ = dyn_.x();
  const std::vector<double>& z_ = dyn_.z();
  std::vector<int8_t> present_;

  std::vector<double> hi_, lo_;
  int64_t current_k_ = 0;  // the iteration Run() is in

  // What repeats need: the last two gradients and fluxes published (lean, as sent).
  std::deque<pev::gradient_t> sent_gradients_;
  std::deque<pev::flux_t> sent_fluxes_;
  RepeatDelay gradient_delay_, flux_delay_;
  Clock::time_point listening_since_{};  // silence before this does not count
  Clock::time_point last_poll_{};
  Clock::time_point last_heartbeat_{};
  int stalls_ = 0;
  int64_t repeats_ = 0;
  int64_t timed_out_rounds_ = 0;
};

}  // namespace pevsched
