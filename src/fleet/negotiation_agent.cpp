#include "fleet/negotiation_agent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/dynamics/resolved_step.hpp"
#include "core/problem/energy_multipliers.hpp"
#include "core/termination/spread_consensus.hpp"
#include "core/termination/termination.hpp"
#include "protocol/active_slots.hpp"
#include "protocol/codec.hpp"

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
      dyn_(horizon, self),
      gradient_delay_(MakeRepeatDelay(options)),
      flux_delay_(MakeRepeatDelay(options)) {
  const Problem& p = h_.problem;
  active_ = ActiveSlotList(p.ActiveRow(self_), T_);
  window_ = SpreadWindow(h_.termination, h_.schedule, h_.graph);
  hi_.assign(T_, 0.0);
  lo_.assign(T_, 0.0);
  if (IsGrid()) balance0_ = BalanceErrorRel(p, h_.x0);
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
  in.time = dyn_.step().Time(k);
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
  dyn_.BeginStep();
  pev::flux_t flux{};
  for (size_t n = 0; n < edges_.size(); ++n) {
    const IncidentEdge& e = edges_[n];
    if (!dyn_.Computes(n)) continue;
    const pev::gradient_t* g = present_[e.peer] ? inbox_.Gradient(k, e.peer) : nullptr;
    dyn_.ComputeFlux(n, k, g ? g->z.data() : nullptr);
    if (!dyn_.edge_mode()) continue;
    flux.peer.push_back(e.peer);
    flux.last.push_back(dyn_.delta(n).empty() ? std::vector<double>(active_.size(), 0.0)
                                              : Gather(dyn_.delta(n).data(), active_));
    flux.cumulative.push_back(Gather(counters_[n].data(), active_));
  }
  if (dyn_.edge_mode()) {
    flux.slots = T_;
    flux.num_active = static_cast<int32_t>(active_.size());
    flux.num_edges = static_cast<int32_t>(flux.peer.size());
    if (flux.num_edges > 0) {
      publisher_.Publish(channels_.flux, &flux, k, Copies());
      Remember(&sent_fluxes_, flux);
    }
    AwaitFluxes(k);
    ApplyOwnerFluxes(k);
  }
  dyn_.FinishStep();
}

void NegotiationAgent::ApplyOwnerFluxes(int64_t k) {
  for (size_t n = 0; n < edges_.size(); ++n) {
    const IncidentEdge& e = edges_[n];
    if (e.owner) continue;
    // Exactly this iteration's flux when every earlier one was applied (no loss: the
    // simulator's arithmetic); otherwise catch up to the newest cumulative counter heard.
    const pev::flux_t* f = inbox_.Flux(k, e.peer);
    const bool in_step = f != nullptr && dyn_.InStep(n, k);
    if (!in_step) f = inbox_.LatestFlux(e.peer);
    if (!f || f->header.iteration <= dyn_.applied_through(n)) continue;
    for (int r = 0; r < f->num_edges; ++r)
      if (f->peer[r] == self_) dyn_.ApplyOwnerFlux(n, f->header.iteration, in_step, f->last[r], f->cumulative[r]);
  }
}

// A station after round 1 of iteration k: the grid's decision, or why it has to decide alone.
int8_t NegotiationAgent::HearGridDecision(int64_t k, std::string* criterion, bool* grid_heard) {
  const int grid = h_.stations;
  const pev::gradient_t* g = inbox_.Gradient(k, grid);
  const pev::gradient_t* newest = inbox_.LastGradient(grid);
  if (g) {
    *criterion = g->criterion;
    return g->finished;
  }
  if (inbox_.Plan() || (newest && newest->header.iteration > k && newest->finished)) {
    *criterion = "grid_finished";  // we missed its decision, but the grid is done
    return pev::gradient_t::FINISH_HERE;
  }
  if (k >= h_.termination.max_iterations) {
    *criterion = ToString(TerminationCriterion::kIterationBudget);
    return pev::gradient_t::FINISH_HERE;
  }
  if (!Alive(grid)) {
    *criterion = "grid_silent";
    *grid_heard = false;
    return pev::gradient_t::FINISH_HERE;
  }
  return pev::gradient_t::GOING_ON;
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
    dyn_.ComputeGradient(k);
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
      finished = HearGridDecision(k, &criterion, &result.grid_heard);
    }
    if (finished != pev::gradient_t::GOING_ON) {
      result.iterations = k;
      result.criterion = criterion;
      result.result_iteration = finished == pev::gradient_t::FINISH_PREVIOUS ? k - 1 : k;
      if (finished == pev::gradient_t::FINISH_PREVIOUS) dyn_.RestorePrevious();
      break;
    }
    UpdateConsensus(k);
    Step(k);
  }
  result.step = dyn_.step();
  result.stalls = stalls_, result.repeats = repeats_;
  result.timed_out_rounds = timed_out_rounds_;
  result.x = x_;
  result.f = CostValue(h_.problem.costs[self_], x_.data(), h_.problem.ActiveRow(self_), T_);
  result.edges = edges_;
  result.counters = counters_;
  return result;
}

}  // namespace pevsched
