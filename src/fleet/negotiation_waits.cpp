// NegotiationAgent's waits (negotiation_agent.hpp): polling the bus, who is still alive, and
// the two rounds' waits, which repeat the agent's own messages while they last.
#include <algorithm>
#include <chrono>
#include <optional>

#include "fleet/negotiation_agent.hpp"

namespace pevsched {

using std::chrono::milliseconds;

void NegotiationAgent::Poll(Clock::duration wait) {
  const auto asked = std::max<int64_t>(std::chrono::ceil<milliseconds>(wait).count(), 1);
  const auto stall = milliseconds(options_.stall_ms);
  const auto before = Clock::now();
  bus_.Handle(static_cast<int>(asked));
  const auto after = Clock::now();
  if (after - before > milliseconds(asked) + stall || before - last_poll_ > stall) {
    listening_since_ = after;
    ++stalls_;
    while (bus_.Handle(0) > 0) {
    }
  }
  last_poll_ = Clock::now();
}

// Every wait starts right after the agent's own publish: a wait that completes before any
// repeat is a response time.
template <class NextDeadline>
void NegotiationAgent::Listen(RepeatDelay& delay, NextDeadline next_deadline) {
  int repeats = 0;
  auto since = Clock::now();
  bool done = false;
  while (const std::optional<Clock::time_point> deadline = next_deadline(&done)) {
    const auto due = since + delay.Delay(repeats);
    const auto now = Clock::now();
    if (now >= due) {
      RepeatOwn();
      ++repeats;
      since = Clock::now();
      continue;
    }
    Poll(std::min(*deadline, due) - now);
    Heartbeat();
  }
  if (done && repeats == 0) delay.Observe(Clock::now() - since);
}

// The grid agent's proof of life while it waits (for a slow station, or slowly, on a starved
// host): its newest gradient again, a repeat every receiver already holds, so it changes
// nothing but the stations' LastHeard; its header carries the grid's iteration.
void NegotiationAgent::Heartbeat() {
  if (!IsGrid() || sent_gradients_.empty()) return;
  const auto now = Clock::now();
  if (now - last_heartbeat_ < milliseconds(options_.heartbeat_ms)) return;
  last_heartbeat_ = now;
  publisher_.Repeat(channels_.gradient, sent_gradients_.back());
}

int64_t NegotiationAgent::Newest(int sender, bool flux) const {
  if (flux) {
    const pev::flux_t* f = inbox_.LatestFlux(sender);
    return f ? f->header.iteration : -1;
  }
  const pev::gradient_t* g = inbox_.LastGradient(sender);
  return g ? g->header.iteration : -1;
}

// Its repeats carry its last two iterations; a sender publishing gradient(G) has published
// fluxes up to G - 1 at most.
bool NegotiationAgent::MovedPast(int sender, int64_t k, bool flux) const {
  if (flux) return Newest(sender, true) >= k + 2 || Newest(sender, false) >= k + 3;
  return Newest(sender, false) >= k + 2;
}

// Silent for longer than dead_after_ms, or than three rounds if rounds are longer than that
// (a station may wait up to three round timeouts for the grid before it speaks again), while
// this process was listening.
bool NegotiationAgent::Alive(int agent) const {
  // Not polled for longer than a stall: this process was stopped or starved between polls
  // (outside Poll, which would have noticed), so nothing it has not heard can be judged yet.
  if (Clock::now() - last_poll_ > milliseconds(options_.stall_ms)) return present_[agent];
  const int grid = h_.stations;
  const int limit_ms = std::max(agent == grid ? options_.grid_dead_after_ms : options_.dead_after_ms,
                                3 * options_.round_timeout_ms);
  const auto since = std::max(inbox_.LastHeard(agent), listening_since_);
  return present_[agent] && Clock::now() - since < milliseconds(limit_ms);
}

void NegotiationAgent::AwaitGradients(int64_t k, const std::vector<int>& from) {
  std::vector<int> expected;
  for (int s : from)
    if (Alive(s)) expected.push_back(s);
  // Stations' messages get one round timeout. The grid agent speaks last, after waiting up to
  // that long for every station, so a station waits up to three for the grid: otherwise, under
  // loss, it would always give up just before the grid's decision arrives.
  const int grid = h_.stations;
  const auto start = Clock::now();
  const auto station_deadline = start + milliseconds(options_.round_timeout_ms);
  const auto grid_deadline = start + milliseconds(3 * options_.round_timeout_ms);
  bool timed_out = false;
  auto next_deadline = [&](bool* complete) -> std::optional<Clock::time_point> {
    if (!IsGrid() && (inbox_.Plan() || Newest(grid, false) > k)) return std::nullopt;  // decided
    const auto now = Clock::now();
    std::optional<Clock::time_point> wait;
    bool missing = false;
    for (int s : expected) {
      if (inbox_.Gradient(k, s) || MovedPast(s, k, false)) continue;
      missing = true;
      const auto deadline = s == grid ? grid_deadline : station_deadline;
      if (now < deadline && (!wait || deadline > *wait)) wait = deadline;
    }
    *complete = !missing;
    timed_out = missing && !wait;
    return wait;
  };
  Listen(gradient_delay_, next_deadline);
  timed_out_rounds_ += timed_out;
}

void NegotiationAgent::AwaitFluxes(int64_t k) {
  std::vector<int> owners;
  for (const IncidentEdge& e : edges_)
    if (!e.owner && Alive(e.peer)) owners.push_back(e.peer);
  const auto deadline = Clock::now() + milliseconds(options_.round_timeout_ms);
  bool timed_out = false;
  auto next_deadline = [&](bool* complete) -> std::optional<Clock::time_point> {
    *complete = !owners.empty();
    for (int s : owners)
      if (!inbox_.Flux(k, s) && !MovedPast(s, k, true)) *complete = false;
    if (*complete || owners.empty()) return std::nullopt;
    if (Clock::now() >= deadline) {
      timed_out = true;
      return std::nullopt;
    }
    return deadline;
  };
  Listen(flux_delay_, next_deadline);
  timed_out_rounds_ += timed_out;
}

}  // namespace pevsched
