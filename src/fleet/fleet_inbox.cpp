#include "fleet/fleet_inbox.hpp"

#include <limits>

#include "core/noise/counter_rng.hpp"
#include "protocol/active_slots.hpp"
#include "protocol/codec.hpp"

namespace pevsched {
namespace {

constexpr int kGradientChannel = 1;
constexpr int kFluxChannel = 2;

}  // namespace

FleetInbox::FleetInbox(Bus& bus, const FleetChannels& ch, const InboxIdentity& id,
                       const NegotiationOptions& options)
    : bus_(bus), id_(id), options_(options), last_heard_(id.agents, std::chrono::steady_clock::now()) {
  filter_.fleet_id = benchmark_filter_.fleet_id = id.fleet_id;
  filter_.horizon_id = benchmark_filter_.horizon_id = id.horizon_id;
  filter_.sender_min = 0;
  filter_.sender_max = id.agents - 1;
  benchmark_filter_.sender_min = benchmark_filter_.sender_max = kBenchmarkSender;
  // Staleness is judged per channel below: a late flux still carries useful cumulative counters.
  filter_.min_iteration = benchmark_filter_.min_iteration = std::numeric_limits<int32_t>::min();
  if (id.instance && id.instance->problem.agents() == id.agents && id.instance->problem.slots == id.slots)
    for (int a = 0; a < id.agents; ++a) active_.push_back(ActiveSlotList(id.instance->problem.ActiveRow(a), id.slots));
  bus.Subscribe("^" + ch.horizon + "$", [this](const ReceivedMessage& m) { OnHorizon(m); });
  bus.Subscribe("^" + ch.problem + "$", [this](const ReceivedMessage& m) { OnProblem(m); });
  bus.Subscribe("^" + ch.gradient + "$", [this](const ReceivedMessage& m) { OnGradient(m); });
  bus.Subscribe("^" + ch.flux + "$", [this](const ReceivedMessage& m) { OnFlux(m); });
  bus.Subscribe("^" + ch.allocation + "$", [this](const ReceivedMessage& m) { OnAllocation(m); });
  bus.Subscribe("^" + ch.plan + "$", [this](const ReceivedMessage& m) { OnPlan(m); });
  bus.Subscribe("^" + ch.benchmark + "$", [this](const ReceivedMessage& m) { OnBenchmark(m); });
}

void FleetInbox::SetRelevantSenders(const std::vector<int>& senders) {
  relevant_.assign(id_.agents, 0);
  for (int s : senders)
    if (s >= 0 && s < id_.agents) relevant_[s] = 1;
}

// The sender id sits at a fixed offset: the 8-byte fingerprint, then header_t's fleet_id and
// horizon_id (nested structs are encoded without their own fingerprint), big-endian.
bool FleetInbox::Irrelevant(const ReceivedMessage& m) {
  constexpr size_t kSenderOffset = 8 + 8 + 8;
  if (relevant_.empty() || m.size < kSenderOffset + 4) return false;
  const auto* b = static_cast<const uint8_t*>(m.data) + kSenderOffset;
  const int32_t sender = static_cast<int32_t>((uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) |
                                              (uint32_t{b[2]} << 8) | uint32_t{b[3]});
  if (sender < 0 || sender >= id_.agents || relevant_[sender]) return false;  // decode and judge
  ++skipped_;
  return true;
}

namespace {

template <class M>
void Retire(std::map<std::pair<int64_t, int>, M>* held, std::set<std::pair<int64_t, int>>* retired, int64_t oldest) {
  const auto end = held->lower_bound({oldest, -1000});
  for (auto it = held->begin(); it != end; ++it) retired->insert(it->first);
  held->erase(held->begin(), end);
  retired->erase(retired->begin(), retired->lower_bound({oldest - 3, -1000}));
}

}  // namespace

void FleetInbox::AdvanceTo(int64_t k) {
  oldest_ = k - 1;
  Retire(&gradients_, &retired_gradients_, oldest_);
  Retire(&fluxes_, &retired_fluxes_, oldest_);
  deliveries_.erase(deliveries_.begin(), deliveries_.lower_bound({oldest_, -1000, -1000}));
}

template <class T>
bool FleetInbox::Accept(const ReceivedMessage& m, T* out, bool from_benchmark) {
  ++received_;
  const DropReason r = Screen(m, from_benchmark ? benchmark_filter_ : filter_, out);
  if (r != DropReason::kNone) return Drop(r);
  if (!from_benchmark && out->header.sender_id == id_.self) return Drop(DropReason::kOwnMessage);
  return true;
}

bool FleetInbox::Unpack(pev::gradient_t* g) const {
  const int sender = g->header.sender_id;
  if (active_.empty() || g->slots != id_.slots) return false;
  const std::vector<int>& slots = active_[static_cast<size_t>(sender)];
  if (g->num_active != static_cast<int>(slots.size()) || (g->num_spread != 0 && g->num_spread != g->num_active))
    return false;
  const auto x0 = id_.instance->x0.row(sender);
  std::vector<double> z(id_.slots, 0.0), x(x0.data(), x0.data() + id_.slots);
  std::vector<double> hi(id_.slots, 0.0), lo(id_.slots, 0.0);
  Scatter(g->z, slots, &z);
  Scatter(g->x, slots, &x);
  if (g->num_spread > 0) {
    Scatter(g->spread_hi, slots, &hi);
    Scatter(g->spread_lo, slots, &lo);
  }
  for (std::vector<double>& echo : g->echo_applied) {
    std::vector<double> full(id_.slots, 0.0);
    Scatter(echo, slots, &full);
    echo = std::move(full);
  }
  g->z = std::move(z);
  g->x = std::move(x);
  g->spread_hi = std::move(hi);
  g->spread_lo = std::move(lo);
  g->num_active = g->num_spread = id_.slots;
  return true;
}

bool FleetInbox::Unpack(pev::flux_t* f) const {
  if (active_.empty() || f->slots != id_.slots) return false;
  const std::vector<int>& slots = active_[static_cast<size_t>(f->header.sender_id)];
  if (f->num_active != static_cast<int>(slots.size())) return false;
  for (auto* rows : {&f->cumulative, &f->last})
    for (std::vector<double>& row : *rows) {
      std::vector<double> full(id_.slots, 0.0);
      Scatter(row, slots, &full);
      row = std::move(full);
    }
  f->num_active = id_.slots;
  return true;
}

bool FleetInbox::InjectedLoss(int sender, int64_t iteration, int channel) {
  if (options_.loss_probability <= 0.0) return false;
  const uint64_t copy = deliveries_[{iteration, sender, channel}]++;
  const uint64_t h = HashCounter(options_.loss_seed, static_cast<uint64_t>(id_.self),
                                 static_cast<uint64_t>(sender), static_cast<uint64_t>(iteration),
                                 static_cast<uint64_t>(channel) | copy << 8, 0x1055);
  return ToOpenUnit(h) < options_.loss_probability;
}

void FleetInbox::TrackSeq(int sender, int channel, int64_t seq) {
  constexpr double kWeight = 1.0 / 256;
  const auto [it, first] = last_seq_.try_emplace({sender, channel}, seq);
  if (first) return;
  if (seq <= it->second) return;  // reordered or duplicated: no news about loss
  for (int64_t gap = seq - it->second - 1; gap > 0 && loss_estimate_ < 0.999; --gap)
    loss_estimate_ += kWeight * (1.0 - loss_estimate_);
  loss_estimate_ -= kWeight * loss_estimate_;
  it->second = seq;
}

void FleetInbox::OnHorizon(const ReceivedMessage& m) {
  pev::horizon_t msg;
  if (!Accept(m, &msg)) return;
  if (msg.header.sender_id != id_.agents - 1) return (void)Drop(DropReason::kUnknownSender);
  if (msg.slots != id_.slots || msg.stations != id_.agents - 1) return (void)Drop(DropReason::kBadShape);
  horizon_ = msg;
  ++announcements_heard_;
}

void FleetInbox::OnProblem(const ReceivedMessage& m) {
  pev::agent_problem_t msg;
  if (!Accept(m, &msg)) return;
  if (msg.slots != id_.slots) return (void)Drop(DropReason::kBadShape);
  problems_[msg.header.sender_id] = msg;
}

// A copy of a message already held is dropped before it is unpacked: repeats must be cheap.
void FleetInbox::OnGradient(const ReceivedMessage& m) {
  if (Irrelevant(m)) return;
  pev::gradient_t msg;
  if (!Accept(m, &msg)) return;
  const int sender = msg.header.sender_id;
  if (InjectedLoss(sender, msg.header.iteration, kGradientChannel)) return (void)Drop(DropReason::kInjectedLoss);
  TrackSeq(sender, kGradientChannel, msg.header.seq);
  last_heard_[sender] = std::chrono::steady_clock::now();
  const std::pair<int64_t, int> key{msg.header.iteration, sender};
  if (msg.header.iteration < oldest_)
    return (void)Drop(retired_gradients_.count(key) ? DropReason::kRepeat : DropReason::kStaleIteration);
  if (const auto held = gradients_.find(key); held != gradients_.end())
    return (void)Drop(Copy(held->second.header, msg.header));
  if (!Unpack(&msg)) return (void)Drop(DropReason::kBadShape);
  // (LCM's generated structs leave their numbers uninitialised: never compare a fresh one.)
  const auto last = last_gradient_.find(sender);
  if (last == last_gradient_.end() || msg.header.iteration >= last->second.header.iteration)
    last_gradient_[sender] = msg;
  gradients_.emplace(key, std::move(msg));
}

void FleetInbox::OnFlux(const ReceivedMessage& m) {
  if (Irrelevant(m)) return;
  pev::flux_t msg;
  if (!Accept(m, &msg)) return;
  const int sender = msg.header.sender_id;
  if (InjectedLoss(sender, msg.header.iteration, kFluxChannel)) return (void)Drop(DropReason::kInjectedLoss);
  TrackSeq(sender, kFluxChannel, msg.header.seq);
  last_heard_[sender] = std::chrono::steady_clock::now();
  const std::pair<int64_t, int> key{msg.header.iteration, sender};
  if (const auto held = fluxes_.find(key); held != fluxes_.end())
    return (void)Drop(Copy(held->second.header, msg.header));
  if (!Unpack(&msg)) return (void)Drop(DropReason::kBadShape);
  // A late flux still carries useful cumulative counters.
  auto latest = latest_flux_.find(sender);
  if (latest == latest_flux_.end() || msg.header.iteration > latest->second.header.iteration)
    latest_flux_[sender] = msg;
  if (msg.header.iteration < oldest_)
    return (void)Drop(retired_fluxes_.count(key) ? DropReason::kRepeat : DropReason::kStaleIteration);
  fluxes_.emplace(key, std::move(msg));
}

void FleetInbox::OnAllocation(const ReceivedMessage& m) {
  pev::allocation_t msg;
  if (!Accept(m, &msg)) return;
  if (msg.slots != id_.slots) return (void)Drop(DropReason::kBadShape);
  allocations_[msg.header.sender_id] = msg;
  ++allocations_heard_;
}

void FleetInbox::OnPlan(const ReceivedMessage& m) {
  pev::plan_t msg;
  if (!Accept(m, &msg)) return;
  if (msg.header.sender_id != id_.agents - 1) return (void)Drop(DropReason::kUnknownSender);
  if (msg.slots != id_.slots || msg.stations != id_.agents - 1) return (void)Drop(DropReason::kBadShape);
  last_heard_[msg.header.sender_id] = std::chrono::steady_clock::now();
  plan_ = msg;
}

void FleetInbox::OnBenchmark(const ReceivedMessage& m) {
  pev::benchmark_t msg;
  if (!Accept(m, &msg, true)) return;
  if (msg.slots != id_.slots || msg.agents != id_.agents) return (void)Drop(DropReason::kBadShape);
  benchmark_ = msg;
}

std::chrono::steady_clock::time_point FleetInbox::LastHeard(int sender) const {
  return last_heard_.at(sender);
}

const pev::gradient_t* FleetInbox::Gradient(int64_t k, int sender) const {
  const auto it = gradients_.find({k, sender});
  return it == gradients_.end() ? nullptr : &it->second;
}
const pev::flux_t* FleetInbox::Flux(int64_t k, int sender) const {
  const auto it = fluxes_.find({k, sender});
  return it == fluxes_.end() ? nullptr : &it->second;
}
const pev::flux_t* FleetInbox::LatestFlux(int sender) const {
  const auto it = latest_flux_.find(sender);
  return it == latest_flux_.end() ? nullptr : &it->second;
}
const pev::agent_problem_t* FleetInbox::Problem(int sender) const {
  const auto it = problems_.find(sender);
  return it == problems_.end() ? nullptr : &it->second;
}
const pev::allocation_t* FleetInbox::Allocation(int sender) const {
  const auto it = allocations_.find(sender);
  return it == allocations_.end() ? nullptr : &it->second;
}
const pev::gradient_t* FleetInbox::LastGradient(int sender) const {
  const auto it = last_gradient_.find(sender);
  return it == last_gradient_.end() ? nullptr : &it->second;
}

}  // namespace pevsched
