#pragma once
// Receives, validates and buffers a fleet's messages for one process: the fleet's one receive
// screen. Every message goes through transport's Screen (decode, header, finiteness), then the
// fleet's own checks (sizes, who may send what, staleness, duplicates, the seeded loss), and
// anything that fails is dropped and counted by DropReason before it can reach an allocation.
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>

#include "core/dynamics/allocation_instance.hpp"
#include "protocol/fleet_channels.hpp"
#include "fleet/negotiation_options.hpp"
#include "transport/bus.hpp"
#include "protocol/message_checks.hpp"

#include "pev/agent_problem_t.hpp"
#include "pev/allocation_t.hpp"
#include "pev/benchmark_t.hpp"
#include "pev/flux_t.hpp"
#include "pev/gradient_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"

namespace pevsched {

struct InboxIdentity {
  int64_t fleet_id = 1;
  int64_t horizon_id = 0;
  int self = 0;    // this process's sender id
  int agents = 1;  // n + 1: stations 0..n-1 and the grid agent n
  int slots = 1;
  // The horizon: whose slots are active, and x0. Lean gradients and fluxes carry active slots
  // only, and the inbox unpacks them to full rows against this (x off the active slots is x0);
  // without it every gradient and flux is dropped as bad_shape.
  const AllocationInstance* instance = nullptr;
};

class FleetInbox {
 public:
  FleetInbox(Bus& bus, const FleetChannels& channels, const InboxIdentity& id,
             const NegotiationOptions& options);

  // Gradient and flux messages from other senders are skipped before decoding: with every
  // process hearing every multicast message, decoding only the neighbours' is what keeps a
  // 40-station fleet fast. Default: every sender.
  void SetRelevantSenders(const std::vector<int>& senders);
  int64_t skipped() const { return skipped_; }

  // Messages of iterations before `k - 1` are stale from now on, and their buffers are freed.
  void AdvanceTo(int64_t k);

  const pev::gradient_t* Gradient(int64_t k, int sender) const;
  const pev::flux_t* Flux(int64_t k, int sender) const;
  // The newest flux heard from an owner, however old: its cumulative counters let a peer
  // catch up on every flux it missed, even when it lags more than one iteration behind.
  const pev::flux_t* LatestFlux(int sender) const;
  const pev::agent_problem_t* Problem(int sender) const;
  const pev::allocation_t* Allocation(int sender) const;
  const std::optional<pev::horizon_t>& LatestHorizon() const { return horizon_; }
  const std::optional<pev::plan_t>& Plan() const { return plan_; }
  const std::optional<pev::benchmark_t>& Benchmark() const { return benchmark_; }
  // The newest gradient heard from a sender, whatever its iteration (for a crashed station).
  const pev::gradient_t* LastGradient(int sender) const;

  // When a gradient, flux or plan from `sender` last arrived, repeats included (the inbox's
  // creation if never): proof that the sender is alive, whether or not the message was new.
  std::chrono::steady_clock::time_point LastHeard(int sender) const;
  // The share of gradient and flux datagrams that never reached this receiver lately, from
  // the gaps in each sender's sequence numbers (an exponential average over about the last
  // 256 datagrams). Lost is lost, whether the network or the seeded --loss model dropped it.
  double LossEstimate() const { return loss_estimate_; }
  // Allocations accepted so far (the grid answers late ones with the plan again).
  int64_t allocations_heard() const { return allocations_heard_; }
  // Horizon announcements accepted so far: a grid still announcing is still gathering stations.
  int64_t announcements_heard() const { return announcements_heard_; }
  // Senders whose problem and whose allocation are in.
  int problems_in() const { return static_cast<int>(problems_.size()); }
  int allocations_in() const { return static_cast<int>(allocations_.size()); }

  // This inbox's drops and those of the bus under it (AuthBus's bad_mac, replayed, ...).
  DropCounters drops() const {
    DropCounters all = drops_;
    all += bus_.TransportDrops();
    return all;
  }
  int64_t received() const { return received_; }

 private:
  // Screen plus the own-message check; counts the drop and returns false if `m` fails.
  template <class T>
  bool Accept(const ReceivedMessage& m, T* out, bool from_benchmark = false);
  bool Drop(DropReason reason) {
    drops_.Add(reason);
    return false;
  }
  // The seeded loss draw for this delivery: the n-th copy of (sender, iteration, channel) that
  // reaches this receiver draws its own number, so a repeat can get through where the first
  // copy was lost, as with real i.i.d. datagram loss.
  bool InjectedLoss(int sender, int64_t iteration, int channel);
  // kRepeat if `held` is the same message sent again (a new seq), else kDuplicate.
  static DropReason Copy(const pev::header_t& held, const pev::header_t& arrived) {
    return held.seq == arrived.seq ? DropReason::kDuplicate : DropReason::kRepeat;
  }
  // Unpacks a lean message to full rows of T slots; false if its sizes are not the sender's.
  bool Unpack(pev::gradient_t* g) const;
  bool Unpack(pev::flux_t* f) const;
  bool Irrelevant(const ReceivedMessage& m);

  void OnHorizon(const ReceivedMessage& m);
  void OnProblem(const ReceivedMessage& m);
  void OnGradient(const ReceivedMessage& m);
  void OnFlux(const ReceivedMessage& m);
  void OnAllocation(const ReceivedMessage& m);
  void OnPlan(const ReceivedMessage& m);
  void OnBenchmark(const ReceivedMessage& m);

  Bus& bus_;
  InboxIdentity id_;
  NegotiationOptions options_;
  int64_t oldest_ = 0;
  std::map<std::pair<int64_t, int>, pev::gradient_t> gradients_;
  std::map<std::pair<int64_t, int>, pev::flux_t> fluxes_;
  // Keys freed by AdvanceTo in the last few iterations: a stale copy of one of them is a
  // repeat of what was held, not a message that came too late.
  std::set<std::pair<int64_t, int>> retired_gradients_, retired_fluxes_;
  std::map<int, pev::gradient_t> last_gradient_;
  std::map<int, pev::flux_t> latest_flux_;
  std::map<int, pev::agent_problem_t> problems_;
  std::map<int, pev::allocation_t> allocations_;
  std::optional<pev::horizon_t> horizon_;
  std::optional<pev::plan_t> plan_;
  std::optional<pev::benchmark_t> benchmark_;
  HeaderFilter filter_, benchmark_filter_;
  DropCounters drops_;
  int64_t received_ = 0;
  int64_t skipped_ = 0;
  std::vector<char> relevant_;  // by sender id; empty = all
  std::vector<std::vector<int>> active_;  // by sender id: its active slots
  std::vector<std::chrono::steady_clock::time_point> last_heard_;
  std::map<std::tuple<int64_t, int, int>, uint64_t> deliveries_;  // (iteration, sender, channel)
  int64_t allocations_heard_ = 0;
  int64_t announcements_heard_ = 0;
  // Counts what arrived from `sender` on `channel` against the gaps in its sequence numbers.
  void TrackSeq(int sender, int channel, int64_t seq);
  std::map<std::pair<int, int>, int64_t> last_seq_;  // (sender, channel)
  double loss_estimate_ = 0.0;
};

}  // namespace pevsched
