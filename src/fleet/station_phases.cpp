#include "fleet/station_phases.hpp"

#include <algorithm>
#include <iostream>

#include "protocol/problem_messages.hpp"
#include "charging/state/charging.hpp"
#include "charging/state/station_state.hpp"
#include "fleet/ocpp_sessions.hpp"

namespace pevsched {

// The station's problem under the grid's signal for this horizon, once per session.
const pev::agent_problem_t& ProblemUnder(StationContext& s, const pev::horizon_t& announcement,
                                         std::optional<pev::agent_problem_t>* problem) {
  if (!*problem) {
    s.signal_adopted_slots = AdoptAnnouncedSignal(announcement, &s.fp);
    if (s.signal_adopted_slots > 0)
      std::cerr << "pev-station " << s.self << ": horizon " << s.h.horizon_id << ": the grid's signal differs from "
                << "this station's read in " << s.signal_adopted_slots << " slots; planning with the grid's\n";
    *problem = AgentProblemMessage(s.h.problem, s.h.x0, s.self);
  }
  return **problem;
}

std::optional<pev::horizon_t> AwaitStart(StationContext& s) {
  std::optional<pev::agent_problem_t> problem;
  RetryTimer retry(100);
  auto started = [&] {
    const auto& a = s.inbox.LatestHorizon();
    if (a) ProblemUnder(s, *a, &problem);
    const bool acknowledged = a && s.self < static_cast<int>(a->present.size()) && a->present[s.self];
    if (a && a->start == 0 && !acknowledged && retry.Due()) s.publisher.Publish(s.fp.channels.problem, &*problem, 0);
    return a && a->start == 1;
  };
  // A grid still announcing is still gathering stations: wait while it does.
  const auto announcing = [&] { return s.inbox.announcements_heard(); };
  if (!HandleWhileProgressing(s.bus, s.fp.negotiation.startup_timeout_ms, announcing, started)) return std::nullopt;
  return *s.inbox.LatestHorizon();
}

ServiceExit Admission(const StationContext& s, const pev::horizon_t& start) {
  if (static_cast<uint64_t>(start.config_hash) != s.h.config_hash) {
    std::cerr << "pev-station " << s.self << ": the grid runs another config (hash mismatch)\n";
    return ServiceExit::kBadInput;
  }
  if (s.self >= static_cast<int>(start.present.size()) || !start.present[s.self]) {
    std::cerr << "pev-station " << s.self << ": not admitted to horizon " << s.h.horizon_id << "\n";
    return ServiceExit::kNoHorizon;
  }
  return ServiceExit::kOk;
}

pev::allocation_t AllocationMessage(const NegotiationResult& r, int slots) {
  pev::allocation_t alloc{};
  alloc.slots = slots;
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
  return alloc;
}

// Repeated until the plan arrives: a lost allocation must not cost the horizon.
bool AwaitPlan(StationContext& s, pev::allocation_t alloc, int64_t iteration) {
  auto final_plan = [&] { return s.inbox.Plan() && s.inbox.Plan()->committed != pev::plan_t::PENDING; };
  RetryTimer retry(100);
  bool stamped = false;
  auto plan_heard = [&] {
    if (!final_plan() && retry.Due()) {
      if (stamped) s.publisher.Repeat(s.fp.channels.allocation, alloc);
      else s.publisher.Publish(s.fp.channels.allocation, &alloc, iteration);
      stamped = true;
    }
    return final_plan();
  };
  return HandleUntil(s.bus, s.fp.negotiation.startup_timeout_ms, plan_heard);
}

ServiceExit StationExit(const StationContext& s, bool got_plan, const NegotiationResult& r) {
  if (!got_plan && !r.grid_heard) return ServiceExit::kGridSilent;
  if (!got_plan || s.inbox.Plan()->committed != pev::plan_t::COMMITTED) return ServiceExit::kNotCommitted;
  return ServiceExit::kOk;
}

// What the session has received, for the station file's record of slot k. With chargers.source:
// ocpp it is the meter's (FleetState::delivered_kwh), but never below what the file already
// records for it: a charger rounds its limit down (0.1 W or 0.1 A), so the meter may trail the
// record by a rounding, and the record must stay within the session's need. The horizon's
// targets still use the meter (docs/ocpp.md "The station's side").
static double DeliveredForRecord(const FleetProcess& fp, const StationState& state, int session, int64_t k) {
  if (session < 0) return 0.0;
  double recorded = 0.0;
  for (const auto& [slot, c] : state.committed)
    if (slot < k && c.session == session) recorded += c.energy_kwh;
  return fp.config.chargers.ocpp ? std::max(fp.state.delivered_kwh[session], recorded) : fp.state.delivered_kwh[session];
}

// Keyed by k: a rerun replaces, never adds.
void ApplySlot(StationContext& s, const std::string& state_dir, bool committed, nlohmann::json* stats) {
  const FleetProcess& fp = s.fp;
  StationState state = LoadStationState(state_dir, s.self, fp.sessions, fp.station_specs[s.self]);
  const int64_t k = s.h.horizon_id;
  const std::vector<double>* row = committed ? &s.inbox.Plan()->x[s.self] : nullptr;
  const double planned = row ? (*row)[0] : state.PlanBefore(k).PowerAt(k);
  const int session = s.h.session_of_station[s.self];
  const CommittedSlot applied = ApplyHorizonSlot(fp.sessions, fp.station_specs[s.self], k, session, row,
                                                 DeliveredForRecord(fp, state, session, k), &state);
  SaveStationState(state_dir, state);
  if (row && fp.config.chargers.ocpp) WriteOcppCommit(fp.config, state_dir, s.self, k, *row);
  (*stats)["planned_kw"] = planned;
  (*stats)["committed_kw"] = applied.power_kw;
  (*stats)["applied"] = committed ? "plan" : "fallback";
}

}  // namespace pevsched
