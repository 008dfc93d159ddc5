#include "fleet/grid_phases.hpp"

#include "protocol/problem_messages.hpp"
#include "protocol/message_checks.hpp"  // FitText
#include "protocol/signal_record.hpp"

namespace pevsched {
namespace {

// The announcement of horizon h before it starts: P(t) and where each slot's came from, the
// seed, the config hash, nobody present. The builder sizes the signal record to the horizon's
// slots (SetSupply), so SetSignalRecord cannot refuse it.
pev::horizon_t Announcement(const FleetHorizon& h) {
  pev::horizon_t a{};
  a.slots = h.problem.slots;
  a.available_kw.assign(h.problem.b.data(), h.problem.b.data() + h.problem.slots);
  a.seed = static_cast<int64_t>(h.seed);
  a.stations = h.stations;
  a.config_hash = static_cast<int64_t>(h.config_hash);
  a.start = 0;
  a.present.assign(h.stations, 0);
  SetSignalRecord({h.signal_stale, h.cap_source, h.cap_event, h.price_event, h.signal_cap_kw, h.signal_price}, &a);
  return a;
}

}  // namespace

std::optional<pev::horizon_t> AnnounceHorizon(GridContext& g) {
  const int n = g.h.stations;
  pev::horizon_t announce = Announcement(g.h);
  pev::agent_problem_t own = AgentProblemMessage(g.h.problem, g.h.x0, n);
  RetryTimer retry(100);
  // `present` acknowledges whose problem is in already, so they stop sending it: 200 stations
  // each repeating a 5 KB problem every 100 ms to 200 receivers flooded the host at start-up.
  auto all_in = [&] {
    if (retry.Due()) {
      for (int i = 0; i < n; ++i) announce.present[i] = g.inbox.Problem(i) ? 1 : 0;
      g.publisher.Publish(g.fp.channels.horizon, &announce, 0);
      g.publisher.Publish(g.fp.channels.problem, &own, 0);
    }
    for (int i = 0; i < n; ++i)
      if (!g.inbox.Problem(i)) return false;
    return true;
  };
  // Until every station is in, or none joined for a start-up timeout.
  HandleWhileProgressing(g.bus, g.fp.negotiation.startup_timeout_ms, [&] { return g.inbox.problems_in(); }, all_in);
  int present_count = 0;
  for (int i = 0; i < n; ++i) present_count += (announce.present[i] = g.inbox.Problem(i) ? 1 : 0);
  if (present_count == 0) return std::nullopt;
  announce.start = 1;
  // Repeated: a lost start costs a station the whole horizon.
  g.publisher.Publish(g.fp.channels.horizon, &announce, 0, 3);
  return announce;
}

PlanResult CollectAllocations(GridContext& g, NegotiationAgent& agent, const std::vector<int8_t>& present,
                              const NegotiationResult& r) {
  const int n = g.h.stations, T = g.h.problem.slots;
  pev::plan_t pending{};
  pending.slots = T;
  pending.stations = n;
  pending.x.assign(n, std::vector<double>(T, 0.0));
  pending.s.assign(T, 0.0);
  pending.committed = pev::plan_t::PENDING;
  pending.reason = "collecting allocations";
  RetryTimer retry(50);
  auto allocations_in = [&] {
    if (retry.Due()) {
      g.publisher.Publish(g.fp.channels.plan, &pending, r.iterations);
      agent.RepeatOwn();
    }
    for (int i = 0; i < n; ++i)
      if (present[i] && !g.inbox.Allocation(i)) return false;
    return true;
  };
  // Until every present station's allocation is in, or none came for 4 round timeouts and 1 s.
  HandleWhileProgressing(g.bus, g.fp.negotiation.round_timeout_ms * 4 + 1000,
                         [&] { return g.inbox.allocations_in(); }, allocations_in);
  return BuildPlan(g.h, g.inbox, r);
}

pev::plan_t PlanMessage(const FleetHorizon& h, const PlanResult& plan) {
  const int n = h.stations, T = h.problem.slots;
  pev::plan_t msg{};
  msg.slots = T;
  msg.stations = n;
  for (int i = 0; i < n; ++i) msg.x.emplace_back(plan.x.row(i).data(), plan.x.row(i).data() + T);
  msg.s.assign(plan.x.row(n).data(), plan.x.row(n).data() + T);
  msg.balance_error_rel = plan.balance_error_rel;
  msg.projection_kw = plan.projection_kw;
  msg.projection_total_kw = plan.projection_total_kw;
  msg.committed = plan.committed ? 1 : 0;
  msg.reason = FitText(plan.reason);
  return msg;
}

// Stations resend their allocation until they hear the plan: answer every late one (at most
// every 100 ms) while waiting for the benchmark, and then until they are quiet.
void CommitPlan(GridContext& g, const PlanResult& plan, int64_t iteration, int benchmark_wait_ms) {
  pev::plan_t msg = PlanMessage(g.h, plan);
  auto publish = [&] { g.publisher.Publish(g.fp.channels.plan, &msg, iteration); };
  for (int rep = 0; rep < 5; ++rep) {
    publish();
    HandleUntil(g.bus, 40, [] { return false; });
  }
  int64_t answered = g.inbox.allocations_heard();
  RetryTimer retry(100);
  auto answer_late = [&] {
    if (g.inbox.allocations_heard() != answered && retry.Due()) {
      answered = g.inbox.allocations_heard();
      publish();
    }
  };
  // The benchmark's optimum, for the summary (it may still be solving).
  HandleUntil(g.bus, benchmark_wait_ms, [&] {
    answer_late();
    return g.inbox.Benchmark().has_value();
  });
  publish();
  // Quiet for longer than a station's retry period (100 ms), or 3 s at most.
  for (int64_t before = -1, round = 0; before != g.inbox.allocations_heard() && round < 20; ++round) {
    before = g.inbox.allocations_heard();
    HandleUntil(g.bus, 150, [&] {
      answer_late();
      return false;
    });
  }
}

}  // namespace pevsched
