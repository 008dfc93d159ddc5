#include "fleet/station_session.hpp"

#include <iostream>
#include <vector>

#include <fmt/format.h>

#include "protocol/problem_messages.hpp"
#include "charging/state/charging.hpp"
#include "charging/state/station_state.hpp"

namespace pevsched {

StationReport RunStationSession(const FleetProcess& fp, Bus& bus, const StationSessionOptions& options) {
  const FleetHorizon& h = fp.horizon;
  const int self = options.station;
  StationReport report;
  const InboxIdentity id = InboxFor(h, self);
  FleetInbox inbox(bus, fp.channels, id, fp.negotiation);
  auto finish = [&](ServiceExit code) {
    report.Close(code, inbox);
    return report;
  };
  pev::agent_problem_t problem = AgentProblemMessage(h.problem, h.x0, self);
  int64_t seq_problem = 0, seq_alloc = 0;

  // Start-up: answer every announcement with our problem until the grid says start.
  RetryTimer problem_retry(100), alloc_retry(100);
  auto started = [&] {
    const auto& a = inbox.LatestHorizon();
    if (a && a->start == 0 && problem_retry.Due()) {
      problem.header = MakeHeader(h, self, 0, &seq_problem);
      PublishMessage(bus, fp.channels.problem, problem);
    }
    return a && a->start == 1;
  };
  if (!HandleUntil(bus, fp.negotiation.startup_timeout_ms, started)) {
    std::cerr << "pev-station " << self << ": horizon " << h.horizon_id << " never started\n";
    return finish(ServiceExit::kNoHorizon);
  }
  const pev::horizon_t announce = *inbox.LatestHorizon();
  if (static_cast<uint64_t>(announce.config_hash) != h.config_hash) {
    std::cerr << "pev-station " << self << ": the grid runs another config (hash mismatch)\n";
    return finish(ServiceExit::kBadInput);
  }
  std::vector<int8_t> present(announce.present.begin(), announce.present.end());
  present.push_back(1);  // the grid agent
  if (!present[self]) {
    std::cerr << "pev-station " << self << ": not admitted to horizon " << h.horizon_id << "\n";
    return finish(ServiceExit::kNoHorizon);
  }

  NegotiationAgent agent(h, self, bus, inbox, fp.channels, fp.negotiation);
  report.negotiation = agent.Run(present);
  report.negotiated = true;
  const NegotiationResult& r = report.negotiation;

  pev::allocation_t alloc{};
  alloc.header = MakeHeader(h, self, r.iterations, &seq_alloc);
  alloc.slots = h.problem.slots;
  alloc.x = r.x;
  alloc.f = r.f;
  alloc.iterations = static_cast<int32_t>(r.iterations);
  alloc.termination = r.criterion;
  for (size_t e = 0; e < r.edges.size(); ++e) {
    alloc.peer.push_back(r.edges[e].peer);
    alloc.owner.push_back(r.edges[e].owner ? 1 : 0);
    alloc.applied.push_back(r.counters[e]);
  }
  alloc.num_edges = static_cast<int32_t>(alloc.peer.size());
  // Repeat the allocation until the plan arrives: a lost one must not cost the horizon.
  auto final_plan = [&] { return inbox.Plan() && inbox.Plan()->committed != pev::plan_t::PENDING; };
  auto plan_heard = [&] {
    if (!final_plan() && alloc_retry.Due()) PublishMessage(bus, fp.channels.allocation, alloc);
    return final_plan();
  };
  const bool got_plan = HandleUntil(bus, fp.negotiation.startup_timeout_ms, plan_heard);

  nlohmann::json& stats = report.stats;
  stats = {{"station", self}, {"iterations", r.iterations},
           {"termination", r.criterion}, {"grid_heard", r.grid_heard},
           {"stalls", r.stalls}, {"skipped_iterations", r.skipped}, {"repeats", r.repeats},
           {"timed_out_rounds", r.timed_out_rounds},
           {"plan_received", got_plan}};
  ServiceExit code = ServiceExit::kOk;
  if (!got_plan && !r.grid_heard) code = ServiceExit::kGridSilent;
  else if (!got_plan || inbox.Plan()->committed != pev::plan_t::COMMITTED) code = ServiceExit::kNotCommitted;
  // Apply slot k: the committed plan's power, or, when the horizon committed nothing, the plan
  // in force (an earlier horizon's). Keyed by k: a rerun replaces, never adds.
  StationState state = LoadStationState(options.state_dir, self, fp.sessions, fp.station_specs[self]);
  const bool committed = code == ServiceExit::kOk;
  const int64_t k = h.horizon_id;
  const double planned = committed ? inbox.Plan()->x[self][0] : state.PlanBefore(k).PowerAt(k);
  const int session = h.session_of_station[self];
  const CommittedSlot applied =
      ApplyHorizonSlot(fp.sessions, fp.station_specs[self], k, session, committed ? &inbox.Plan()->x[self] : nullptr,
                       session >= 0 ? fp.state.delivered_kwh[session] : 0.0, &state);
  SaveStationState(options.state_dir, state);
  stats["planned_kw"] = planned;
  stats["committed_kw"] = applied.power_kw;
  stats["applied"] = committed ? "plan" : "fallback";
  stats["exit_code"] = static_cast<int>(code);
  WriteServiceStats(options.out_dir, fmt::format("station_{}", self), inbox, stats.dump());
  return finish(code);
}

}  // namespace pevsched
