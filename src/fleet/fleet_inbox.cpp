#include "fleet/fleet_inbox.hpp"

#include <cmath>
#include <exception>

#include "core/noise/counter_rng.hpp"
#include "transport/codec.hpp"

namespace pevsched {
namespace {

bool Finite(const std::vector<double>& v) {
  for (double d : v)
    if (!std::isfinite(d)) return false;
  return true;
}
bool Finite(const std::vector<std::vector<double>>& v) {
  for (const auto& row : v)
    if (!Finite(row)) return false;
  return true;
}

constexpr int kGradientChannel = 1;
constexpr int kFluxChannel = 2;

}  // namespace

FleetInbox::FleetInbox(Bus& bus, const FleetChannels& ch, const InboxIdentity& id,
                       const NegotiationOptions& options)
    : id_(id), options_(options), last_heard_(id.agents, std::chrono::steady_clock::now()) {
  bus.Subscribe("^" + ch.horizon + "$", [this](const ReceivedMessage& m) { OnHorizon(m); });
  bus.Subscribe("^" + ch.problem + "$", [this](const ReceivedMessage& m) { OnProblem(m); });
  bus.Subscribe("^" + ch.gradient + "$", [this](const ReceivedMessage& m) { OnGradient(m); });
  bus.Subscribe("^" + ch.flux + "$", [this](const ReceivedMessage& m) { OnFlux(m); });
  bus.Subscribe("^" + ch.allocation + "$", [this](const ReceivedMessage& m) { OnAllocation(m); });
  bus.Subscribe("^" + ch.plan + "$", [this](const ReceivedMessage& m) { OnPlan(m); });
  bus.Subscribe("^" + ch.benchmark + "$", [this](const ReceivedMessage& m) { OnBenchmark(m); });
}

int64_t FleetInbox::dropped_total() const {
  int64_t total = 0;
  for (const auto& [reason, count] : dropped_)
    if (reason != "own_message") total += count;
  return total;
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

void FleetInbox::AdvanceTo(int64_t k) {
  oldest_ = k - 1;
  gradients_.erase(gradients_.begin(), gradients_.lower_bound({oldest_, -1000}));
  fluxes_.erase(fluxes_.begin(), fluxes_.lower_bound({oldest_, -1000}));
}

template <class T>
bool FleetInbox::DecodeChecked(const ReceivedMessage& m, T* out) {
  ++received_;
  // Decode walks the layout before LCM's decoder can trust a garbage length field.
  if (!Decode(m, out)) {
    Drop("undecodable");
    return false;
  }
  return true;
}

bool FleetInbox::CheckHeader(const pev::header_t& h, bool from_benchmark) {
  if (h.fleet_id != id_.fleet_id) return Drop("foreign_fleet"), false;
  if (h.horizon_id != id_.horizon_id) return Drop("foreign_horizon"), false;
  const bool known = from_benchmark ? h.sender_id == kBenchmarkSender
                                    : (h.sender_id >= 0 && h.sender_id < id_.agents);
  if (!known) return Drop("unknown_sender"), false;
  if (h.sender_id == id_.self && !from_benchmark) return Drop("own_message"), false;
  return true;
}

bool FleetInbox::InjectedLoss(int sender, int64_t iteration, int channel) const {
  if (options_.loss_probability <= 0.0) return false;
  const uint64_t h = HashCounter(options_.loss_seed, static_cast<uint64_t>(id_.self),
                                 static_cast<uint64_t>(sender), static_cast<uint64_t>(iteration),
                                 static_cast<uint64_t>(channel), 0x1055);
  return ToOpenUnit(h) < options_.loss_probability;
}

void FleetInbox::OnHorizon(const ReceivedMessage& m) {
  pev::horizon_t msg;
  if (!DecodeChecked(m, &msg) || !CheckHeader(msg.header)) return;
  if (msg.header.sender_id != id_.agents - 1) return Drop("unknown_sender");
  if (msg.slots != id_.slots || !Finite(msg.available_kw)) return Drop("non_finite");
  horizon_ = msg;
}

void FleetInbox::OnProblem(const ReceivedMessage& m) {
  pev::agent_problem_t msg;
  if (!DecodeChecked(m, &msg) || !CheckHeader(msg.header)) return;
  if (msg.slots != id_.slots || !Finite(msg.x0) || !Finite(msg.price_per_kwh) ||
      !std::isfinite(msg.a) || !std::isfinite(msg.gamma) || !Finite(msg.target_energy_kwh))
    return Drop("non_finite");
  problems_[msg.header.sender_id] = msg;
}

void FleetInbox::OnGradient(const ReceivedMessage& m) {
  if (Irrelevant(m)) return;
  pev::gradient_t msg;
  if (!DecodeChecked(m, &msg) || !CheckHeader(msg.header)) return;
  if (msg.slots != id_.slots || !Finite(msg.z) || !Finite(msg.x) || !std::isfinite(msg.f) ||
      !Finite(msg.spread_hi) || !Finite(msg.spread_lo) || !Finite(msg.echo_applied))
    return Drop("non_finite");
  if (msg.header.iteration < oldest_) return Drop("stale_iteration");
  const std::pair<int64_t, int> key{msg.header.iteration, msg.header.sender_id};
  if (gradients_.count(key)) return Drop("duplicate");
  if (InjectedLoss(msg.header.sender_id, msg.header.iteration, kGradientChannel))
    return Drop("injected_loss");
  last_heard_[msg.header.sender_id] = std::chrono::steady_clock::now();
  // (LCM's generated structs leave their numbers uninitialised: never compare a fresh one.)
  const auto last = last_gradient_.find(msg.header.sender_id);
  if (last == last_gradient_.end() || msg.header.iteration >= last->second.header.iteration)
    last_gradient_[msg.header.sender_id] = msg;
  gradients_.emplace(key, std::move(msg));
}

void FleetInbox::OnFlux(const ReceivedMessage& m) {
  if (Irrelevant(m)) return;
  pev::flux_t msg;
  if (!DecodeChecked(m, &msg) || !CheckHeader(msg.header)) return;
  if (msg.slots != id_.slots || !Finite(msg.cumulative) || !Finite(msg.last))
    return Drop("non_finite");
  if (InjectedLoss(msg.header.sender_id, msg.header.iteration, kFluxChannel))
    return Drop("injected_loss");
  auto latest = latest_flux_.find(msg.header.sender_id);
  if (latest == latest_flux_.end() || msg.header.iteration > latest->second.header.iteration)
    latest_flux_[msg.header.sender_id] = msg;
  if (msg.header.iteration < oldest_) return Drop("stale_iteration");
  const std::pair<int64_t, int> key{msg.header.iteration, msg.header.sender_id};
  if (fluxes_.count(key)) return Drop("duplicate");
  last_heard_[msg.header.sender_id] = std::chrono::steady_clock::now();
  fluxes_.emplace(key, std::move(msg));
}

void FleetInbox::OnAllocation(const ReceivedMessage& m) {
  pev::allocation_t msg;
  if (!DecodeChecked(m, &msg) || !CheckHeader(msg.header)) return;
  if (msg.slots != id_.slots || !Finite(msg.x) || !Finite(msg.applied) || !std::isfinite(msg.f))
    return Drop("non_finite");
  allocations_[msg.header.sender_id] = msg;
}

void FleetInbox::OnPlan(const ReceivedMessage& m) {
  pev::plan_t msg;
  if (!DecodeChecked(m, &msg) || !CheckHeader(msg.header)) return;
  if (msg.header.sender_id != id_.agents - 1) return Drop("unknown_sender");
  if (msg.slots != id_.slots || !Finite(msg.x) || !Finite(msg.s)) return Drop("non_finite");
  plan_ = msg;
}

void FleetInbox::OnBenchmark(const ReceivedMessage& m) {
  pev::benchmark_t msg;
  if (!DecodeChecked(m, &msg) || !CheckHeader(msg.header, true)) return;
  if (msg.slots != id_.slots || !Finite(msg.x_star) || !std::isfinite(msg.f_star))
    return Drop("non_finite");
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
