#include "fleet/negotiation_agent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/dynamics/edge_kernel.hpp"  // EdgeFlux
#include "core/dynamics/resolved_step.hpp"
#include "core/problem/energy_multipliers.hpp"
#include "core/termination/spread_consensus.hpp"
#include "core/termination/termination.hpp"
#include "transport/active_slots.hpp"
#include "transport/codec.hpp"

namespace pevsched {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// Keeps the last two messages published: neighbours lag each other by at most one iteration.
template <class M>
void Remember(std::deque<M>* sent, const M& m) {
  sent->push_back(m);
  if (sent->size() > 2) sent->pop_front();
}

RepeatDelay MakeRepeatDelay(const NegotiationOptions& o) {
  return RepeatDelay(milliseconds(o.repeat_floor_ms), milliseconds(o.round_timeout_ms / 4));
}

}  // namespace

NegotiationAgent::NegotiationAgent(const FleetHorizon& horizon, int self, Bus& bus,
                                   FleetInbox& inbox, FleetPublisher& publisher,
                                   const FleetChannels& channels, const NegotiationOptions& options)
    : h_(horizon),
      self_(self),
      bus_(bus),
      inbox_(inbox),
      publisher_(publisher),
      channels_(channels),
      options_(options),
      T_(horizon.problem.slots),
      a_(horizon.problem.a[self]),
      inv_a_(1.0 / horizon.problem.a[self]),
      psi_(horizon.dynamics),
      gradient_delay_(MakeRepeatDelay(options)),
      flux_delay_(MakeRepeatDelay(options)) {
  const Problem& p = h_.problem;
  active_ = ActiveSlotList(p.ActiveRow(self_), T_);
  mask_.resize(T_);
  for (int t = 0; t < T_; ++t) mask_[t] = p.IsActive(self_, t) ? 1.0 : 0.0;
  for (size_t e = 0; e < h_.graph.edges.size(); ++e) {
    const Edge& edge = h_.graph.edges[e];
    if (edge.i == self_) edges_.push_back({static_cast<int>(e), edge.j, edge.w, true});
    if (edge.j == self_) edges_.push_back({static_cast<int>(e), edge.i, edge.w, false});
  }
  counters_.assign(edges_.size(), std::vector<double>(T_, 0.0));
  applied_through_.assign(edges_.size(), -1);
  const ResolvedStep resolved = ResolveStep(h_.dynamics, p, h_.graph);
  step_ = resolved.step;
  beta_ = resolved.beta;
  if (h_.dynamics.kind == DynamicsKind::kAdaptiveSign) {
    step_state_[0].assign(edges_.size(), std::vector<double>(T_, h_.dynamics.dt));
    sign_state_[0].assign(edges_.size(), std::vector<signed char>(T_, 0));
  }
  window_ = SpreadWindow(h_.termination, h_.schedule, h_.graph);
  x_.assign(h_.x0.row(self_).data(), h_.x0.row(self_).data() + T_);
  x_prev_ = x_;
  x_before_ = x_;
  multipliers_.assign(MultiplierCount(p.costs[self_], p.slots), 0.0);
  hi_.assign(T_, 0.0);
  lo_.assign(T_, 0.0);
  if (IsGrid()) balance0_ = BalanceErrorRel(p, h_.x0);
}

void NegotiationAgent::ComputeGradient(int64_t k) {
  const AgentCost& cost = h_.problem.costs[self_];
  const unsigned char* active = h_.problem.ActiveRow(self_);
  const int every = h_.dynamics.multiplier_every;
  const double weight = h_.dynamics.multiplier_weight;
  if (MultiplierUpdateDue(every, k)) UpdateEnergyMultipliers(cost, x_.data(), active, T_, weight, multipliers_.data());
  z_.resize(T_);
  CostGradient(cost, x_.data(), active, T_, z_.data(),
               every > 0 && !multipliers_.empty() ? multipliers_.data() : nullptr, weight);
  for (int t = 0; t < T_; ++t) z_[t] *= inv_a_;
}

void NegotiationAgent::PublishGradient(int64_t k, int8_t finished, const std::string& criterion) {
  pev::gradient_t g{};
  g.slots = T_;
  g.num_active = static_cast<int32_t>(active_.size());
  g.z = Gather(z_.data(), active_);
  g.x = Gather(x_.data(), active_);
  g.f = CostValue(h_.problem.costs[self_], x_.data(), h_.problem.ActiveRow(self_), T_);
  // The consensus travels only while the spread stop is on: nobody reads it otherwise.
  if (h_.termination.spread_tolerance > 0.0) {
    g.spread_hi = Gather(hi_.data(), active_);
    g.spread_lo = Gather(lo_.data(), active_);
  }
  g.num_spread = static_cast<int32_t>(g.spread_hi.size());
  g.finished = finished;
  g.criterion = criterion;
  // The grid agent's counters never leave it: the plan is built where they are.
  for (size_t e = 0; e < edges_.size() && !IsGrid(); ++e) {
    if (edges_[e].owner) continue;
    g.echo_owner.push_back(edges_[e].peer);
    g.echo_applied.push_back(Gather(counters_[e].data(), active_));
  }
  g.num_echoes = static_cast<int32_t>(g.echo_owner.size());
  publisher_.Publish(channels_.gradient, &g, k, Copies());
  Remember(&sent_gradients_, g);
}

// Enough copies that all of them are lost with probability <= 1 % at the loss this agent sees
// on its own incoming links (a stand-in for its outgoing ones), at most 4; one without loss.
// Waiting for a repeat costs a response time per lost message, and a round waits for its
// unluckiest message: at 10 % loss nearly every round of 40 stations would.
int NegotiationAgent::Copies() const {
  const double p = inbox_.LossEstimate();
  int copies = 1;
  for (double all_lost = p; all_lost > 0.01 && copies < 4; all_lost *= p) ++copies;
  return copies;
}

// Only what a neighbour may still wait for: an agent that published gradient(m + 1) has
// finished iteration m, and the grid's gradient(m) says it has every station's gradient(m)
// (not their flux(m): the grid applies fluxes after its gradient).
void NegotiationAgent::RepeatOwn() {
  const int grid = h_.stations;
  auto wanted = [&](int64_t m, bool flux) {
    for (const IncidentEdge& e : edges_) {
      if (flux && !e.owner) continue;
      if (present_[e.peer] && Newest(e.peer, false) < (e.peer == grid && !flux ? m : m + 1)) return true;
    }
    return false;
  };
  const int copies = Copies();
  for (const pev::gradient_t& g : sent_gradients_)
    if (g.header.iteration >= current_k_ - 1 && wanted(g.header.iteration, false))
      publisher_.Repeat(channels_.gradient, g, copies);
  for (const pev::flux_t& f : sent_fluxes_)
    if (f.header.iteration >= current_k_ - 1 && wanted(f.header.iteration, true))
      publisher_.Repeat(channels_.flux, f, copies);
  ++repeats_;
}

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

int8_t NegotiationAgent::DecideTermination(int64_t k, std::string* criterion, double* heard_cost) {
  const Problem& p = h_.problem;
  const TerminationOptions& term = h_.termination;
  const int n = p.agents();
  // The whole fleet's state as this agent heard it: own x, and every station's gradient(k).
  AgentMatrix x = h_.x0;
  std::vector<const pev::gradient_t*> heard(n, nullptr);
  for (int i = 0; i < n; ++i) {
    if (i == self_) continue;
    heard[i] = inbox_.Gradient(k, i);
    if (!heard[i]) heard[i] = inbox_.LastGradient(i);
    if (heard[i]) std::copy(heard[i]->x.begin(), heard[i]->x.end(), x.row(i).data());
  }
  std::copy(x_.begin(), x_.end(), x.row(self_).data());
  *heard_cost = CostValue(p.costs[self_], x_.data(), p.ActiveRow(self_), T_);
  for (int i = 0; i < n; ++i)
    if (heard[i]) *heard_cost += heard[i]->f;
  // The simulator's rule (CheckTermination) on the fleet as heard.
  TerminationInputs in;
  in.iteration = k;
  in.time = static_cast<double>(k) * h_.dynamics.dt;
  in.finite = x.allFinite();
  in.balance0 = balance0_;
  in.balance = term.drift_tolerance > 0.0 && in.finite ? BalanceErrorRel(p, x) : balance0_;
  if (term.spread_tolerance > 0.0 && k > 0 && k % window_ == 0) {
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      if (i == self_) worst = std::max(worst, AgentSpread(p, i, hi_.data(), lo_.data()));
      else if (heard[i]) worst = std::max(worst, AgentSpread(p, i, heard[i]->spread_hi.data(), heard[i]->spread_lo.data()));
    }
    in.spread_estimate = worst;
  }
  const std::optional<TerminationCriterion> stop = CheckTermination(term, in);
  if (!stop) return pev::gradient_t::GOING_ON;
  *criterion = ToString(*stop);
  // Drift: the previous iterate is the result. Divergence has no good iterate left either way.
  return *stop == TerminationCriterion::kFeasibilityDrift ? pev::gradient_t::FINISH_PREVIOUS
                                                          : pev::gradient_t::FINISH_HERE;
}

void NegotiationAgent::UpdateConsensus(int64_t k) {
  if (h_.termination.spread_tolerance <= 0.0) return;  // as AllocationSolver: no stop, no consensus
  if (k % window_ == 0) {
    hi_ = z_;
    lo_ = z_;
    return;
  }
  for (const IncidentEdge& e : edges_) {
    if (!present_[e.peer] || !h_.schedule.IsActive(e.edge, k)) continue;
    const pev::gradient_t* g = inbox_.Gradient(k, e.peer);
    if (!g) continue;
    MergeSpread(h_.problem, self_, e.peer, g->spread_hi.data(), g->spread_lo.data(), hi_.data(), lo_.data());
  }
}

void NegotiationAgent::Step(int64_t k) {
  const DynamicsOptions& o = h_.dynamics;
  const bool edge_mode = o.mode == Accounting::kEdge;
  const bool adaptive = o.kind == DynamicsKind::kAdaptiveSign;
  const NoiseModel noise(h_.noise);
  x_before_ = x_;
  std::vector<double> momentum;
  if (o.kind == DynamicsKind::kAccelLinear) {
    momentum.resize(T_);
    for (int t = 0; t < T_; ++t) momentum[t] = beta_ * (x_[t] - x_prev_[t]);
    x_prev_ = x_;
  }
  // Each incident edge's contribution to x, applied below in global edge order.
  std::vector<std::vector<double>> delta(edges_.size());
  pev::flux_t flux{};
  for (size_t n = 0; n < edges_.size(); ++n) {
    const IncidentEdge& e = edges_[n];
    const bool computes = e.owner || !edge_mode;
    if (!computes) continue;
    if (edge_mode) {
      flux.peer.push_back(e.peer);
      flux.last.emplace_back(active_.size(), 0.0);
    }
    const pev::gradient_t* g = inbox_.Gradient(k, e.peer);
    if (!present_[e.peer] || !g || !h_.schedule.IsActive(e.edge, k)) {
      if (edge_mode) flux.cumulative.push_back(Gather(counters_[n].data(), active_));
      continue;
    }
    std::vector<double>& d = delta[n];
    d.assign(T_, 0.0);
    const double wdt = e.w * step_;
    const int i = e.owner ? self_ : e.peer, j = e.owner ? e.peer : self_;
    for (int t = 0; t < T_; ++t) {
      const double m = (h_.problem.IsActive(i, t) ? 1.0 : 0.0) * (h_.problem.IsActive(j, t) ? 1.0 : 0.0);
      const double zi = e.owner ? z_[t] : g->z[t];
      const double zj = e.owner ? g->z[t] : z_[t];
      const double u = zi - zj;
      const double view = e.owner ? u : -u;
      const double nu = noise.enabled() ? noise.Draw(self_, e.peer, k, t) : 0.0;
      if (adaptive) {
        if (m == 0.0) continue;
        const double s = Sgn(view + nu);
        d[t] = e.w * AdaptStep(o, s, &step_state_[0][n][t], &sign_state_[0][n][t]) * s;
      } else {
        d[t] = EdgeFlux(psi_, wdt, m, view + nu);
      }
    }
    if (edge_mode) {
      for (int t = 0; t < T_; ++t) counters_[n][t] += d[t];
      flux.last.back() = Gather(d.data(), active_);
      flux.cumulative.push_back(Gather(counters_[n].data(), active_));
    }
  }
  if (edge_mode) {
    flux.slots = T_;
    flux.num_active = static_cast<int32_t>(active_.size());
    flux.num_edges = static_cast<int32_t>(flux.peer.size());
    if (flux.num_edges > 0) {
      publisher_.Publish(channels_.flux, &flux, k, Copies());
      Remember(&sent_fluxes_, flux);
    }
    AwaitFluxes(k);
    for (size_t n = 0; n < edges_.size(); ++n) {
      const IncidentEdge& e = edges_[n];
      if (e.owner) continue;
      // Exactly this iteration's flux when every earlier one was applied (no loss: the
      // simulator's arithmetic); otherwise catch up to the newest cumulative counter heard.
      const pev::flux_t* f = inbox_.Flux(k, e.peer);
      const bool in_step = f != nullptr && applied_through_[n] == k - 1;
      if (!in_step) f = inbox_.LatestFlux(e.peer);
      if (!f || f->header.iteration <= applied_through_[n]) continue;
      for (int r = 0; r < f->num_edges; ++r) {
        if (f->peer[r] != self_) continue;
        std::vector<double>& d = delta[n];
        d.assign(T_, 0.0);
        for (int t = 0; t < T_; ++t) d[t] = in_step ? f->last[r][t] : f->cumulative[r][t] - counters_[n][t];
        counters_[n] = f->cumulative[r];
        applied_through_[n] = f->header.iteration;
      }
    }
  }
  // Apply in global edge order: the owner subtracts, the peer adds (edge); each end subtracts
  // its own view (node). This is the simulator's order of floating-point operations.
  for (size_t n = 0; n < edges_.size(); ++n) {
    if (delta[n].empty()) continue;
    const bool subtract = edges_[n].owner || !edge_mode;
    for (int t = 0; t < T_; ++t) {
      if (subtract) x_[t] -= delta[n][t] * inv_a_;
      else x_[t] += delta[n][t] * inv_a_;
    }
  }
  if (!momentum.empty())
    for (int t = 0; t < T_; ++t) x_[t] += momentum[t];
}

NegotiationResult NegotiationAgent::Run(const std::vector<int8_t>& present) {
  present_ = present;
  NegotiationResult result;
  if (!IsGrid()) {
    std::vector<int> relevant;
    for (const IncidentEdge& e : edges_) relevant.push_back(e.peer);
    inbox_.SetRelevantSenders(relevant);
  }
  std::vector<int> stations, neighbours;
  for (int i = 0; i < h_.stations; ++i) stations.push_back(i);
  for (const IncidentEdge& e : edges_) neighbours.push_back(e.peer);
  const int grid = h_.stations;
  const auto run_start = Clock::now();
  listening_since_ = last_poll_ = run_start;
  for (int64_t k = 0;; ++k) {
    // The grid decided k without us (we were stopped or starved): join it where it is, or
    // at its last decision if that was to finish.
    if (const pev::gradient_t* newest = IsGrid() ? nullptr : inbox_.LastGradient(grid);
        newest && newest->header.iteration >= k) {
      const int64_t to = newest->header.iteration + (newest->finished ? 0 : 1);
      result.skipped += to - k;
      k = to;
    }
    current_k_ = k;
    inbox_.AdvanceTo(k);
    ComputeGradient(k);
    int8_t finished = pev::gradient_t::GOING_ON;
    std::string criterion;
    if (IsGrid()) {
      AwaitGradients(k, stations);
      double cost = 0.0;
      finished = DecideTermination(k, &criterion, &cost);
      result.cost_by_iteration.push_back(cost);
      result.seconds_by_iteration.push_back(std::chrono::duration<double>(Clock::now() - run_start).count());
      PublishGradient(k, finished, criterion);
    } else {
      PublishGradient(k, finished, criterion);
      AwaitGradients(k, neighbours);
      const pev::gradient_t* g = inbox_.Gradient(k, grid);
      const pev::gradient_t* newest = inbox_.LastGradient(grid);
      if (g) {
        finished = g->finished;
        criterion = g->criterion;
      } else if (inbox_.Plan() || (newest && newest->header.iteration > k && newest->finished)) {
        // We missed its decision, but the grid is done.
        finished = pev::gradient_t::FINISH_HERE;
        criterion = "grid_finished";
      } else if (k >= h_.termination.max_iterations) {
        finished = pev::gradient_t::FINISH_HERE;
        criterion = ToString(TerminationCriterion::kIterationBudget);
      } else if (!Alive(grid)) {
        finished = pev::gradient_t::FINISH_HERE;
        criterion = "grid_silent";
        result.grid_heard = false;
      }
    }
    if (finished != pev::gradient_t::GOING_ON) {
      result.iterations = k;
      result.criterion = criterion;
      result.result_iteration = finished == pev::gradient_t::FINISH_PREVIOUS ? k - 1 : k;
      if (finished == pev::gradient_t::FINISH_PREVIOUS) x_ = x_before_;
      break;
    }
    UpdateConsensus(k);
    Step(k);
  }
  result.stalls = stalls_;
  result.repeats = repeats_;
  result.timed_out_rounds = timed_out_rounds_;
  result.x = x_;
  result.f = CostValue(h_.problem.costs[self_], x_.data(), h_.problem.ActiveRow(self_), T_);
  result.edges = edges_;
  result.counters = counters_;
  return result;
}

}  // namespace pevsched
