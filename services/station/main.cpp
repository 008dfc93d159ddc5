// pev-station: one charging station for one horizon. Loads the fleet config and its state,
// publishes its problem, negotiates with its neighbours over LCM, publishes its allocation,
// applies the committed plan to its state and exits (README "Fleet" lists the exit codes).
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/config_error.hpp"
#include "fleet/fleet_process.hpp"
#include "fleet/negotiation_agent.hpp"
#include "fleet/problem_messages.hpp"
#include "fleet/service_cli.hpp"
#include "pev/state/station_state.hpp"
#include "pev/state/charging.hpp"
#include "fleet/fleet_groups.hpp"

using namespace pevsched;

namespace {

struct Args : ServiceArgs {
  int station = -1;
};

int Negotiate(const Args& args, FleetProcess& fp) {
  FleetHorizon& h = fp.horizon;
  const int self = args.station;
  AgentBus opened = OpenAgentBus(fp.lcm_url, fp.agent_groups, h.graph, self, fp.channels);
  if (!opened.good) {
    std::cerr << "pev-station: cannot open LCM at " << fp.lcm_url << "\n";
    return ExitWith(ServiceExit::kFailure);
  }
  Bus& bus = *opened.bus;
  const InboxIdentity id{h.fleet_id, h.horizon_id, self, h.stations + 1, h.problem.slots};
  FleetInbox inbox(bus, fp.channels, id, fp.negotiation);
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
    return ExitWith(ServiceExit::kNoHorizon);
  }
  const pev::horizon_t announce = *inbox.LatestHorizon();
  if (static_cast<uint64_t>(announce.config_hash) != h.config_hash) {
    std::cerr << "pev-station " << self << ": the grid runs another config (hash mismatch)\n";
    return ExitWith(ServiceExit::kBadInput);
  }
  std::vector<int8_t> present(announce.present.begin(), announce.present.end());
  present.push_back(1);  // the grid agent
  if (!present[self]) {
    std::cerr << "pev-station " << self << ": not admitted to horizon " << h.horizon_id << "\n";
    return ExitWith(ServiceExit::kNoHorizon);
  }

  NegotiationAgent agent(h, self, bus, inbox, fp.channels, fp.negotiation);
  const NegotiationResult r = agent.Run(present);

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

  nlohmann::json stats = {{"station", self}, {"iterations", r.iterations},
                          {"termination", r.criterion}, {"grid_heard", r.grid_heard},
                          {"plan_received", got_plan}};
  ServiceExit code = ServiceExit::kOk;
  if (!got_plan && !r.grid_heard) code = ServiceExit::kGridSilent;
  else if (!got_plan || inbox.Plan()->committed != pev::plan_t::COMMITTED) code = ServiceExit::kNotCommitted;
  // Apply slot k: the committed plan's power, or, when the horizon committed nothing, the plan
  // in force (an earlier horizon's). Keyed by k: a rerun replaces, never adds.
  StationState state = LoadStationState(args.state_dir, self);
  const bool committed = code == ServiceExit::kOk;
  const int64_t k = h.horizon_id;
  const double planned = committed ? inbox.Plan()->x[self][0] : state.PlanBefore(k).PowerAt(k);
  const int session = h.session_of_station[self];
  const CommittedSlot applied =
      ApplyHorizonSlot(fp.sessions, fp.station_specs[self], k, session, committed ? &inbox.Plan()->x[self] : nullptr,
                       session >= 0 ? fp.state.delivered_kwh[session] : 0.0, &state);
  SaveStationState(args.state_dir, state);
  stats["planned_kw"] = planned;
  stats["committed_kw"] = applied.power_kw;
  stats["applied"] = committed ? "plan" : "fallback";
  stats["exit_code"] = static_cast<int>(code);
  WriteServiceStats(args.out_dir, fmt::format("station_{}", self), inbox, stats.dump());
  return ExitWith(code);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pev-station: one charging station negotiating one MPC horizon over LCM"};
  Args args;
  AddServiceOptions(app, &args, true);
  app.add_option("--station", args.station, "this station's index, 0..n-1")->required();
  return RunService("pev-station", app, argc, argv, [&] {
    FleetProcess fp = LoadService(args);
    if (args.station < 0 || args.station >= fp.horizon.stations)
      throw ConfigError("--station", 0, "station", fmt::format("expected 0..{}", fp.horizon.stations - 1));
    return Negotiate(args, fp);
  });
}
