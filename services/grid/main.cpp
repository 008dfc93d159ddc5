// pev-grid: the aggregator for one horizon. Announces it (P(t), seed), plays the grid agent,
// decides termination for the fleet, collects the allocations, verifies the balance, commits
// the plan for slot k and writes the MPC state (docs/fleet.md "Fleet (one horizon over LCM)"). The horizon itself is
// RunGridSession (src/fleet/grid_session.hpp); this parses the command line and opens the bus.
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/dynamics/resolved_step.hpp"
#include "fleet/fleet_auth.hpp"
#include "fleet/fleet_groups.hpp"
#include "fleet/fleet_process.hpp"
#include "fleet/grid_session.hpp"
#include "fleet/service_cli.hpp"

using namespace pevsched;

int main(int argc, char** argv) {
  CLI::App app{"pev-grid: the aggregator and grid agent of one MPC horizon"};
  ServiceArgs args;
  GridSessionOptions options;
  AddServiceOptions(app, &args, true);
  app.add_option("--benchmark-wait-ms", options.benchmark_wait_ms, "wait this long for pev-benchmark's optimum");
  bool describe = false;
  app.add_flag("--describe", describe, "print the horizon's size as JSON and exit");
  return RunService("pev-grid", app, argc, argv, [&] {
    FleetProcess fp = LoadService(args);
    const FleetHorizon& h = fp.horizon;
    if (describe) {
      // Datagrams per iteration as tools/run_horizon.sh runs it: the agents, pev-benchmark and
      // one recorder (which joins every group).
      const DeliveryCount d = CountDeliveries(h.graph, 2, 1);
      std::cout << nlohmann::json{{"stations", h.stations}, {"slots", h.problem.slots},
                                  {"horizon", h.horizon_id}, {"lcm_url", fp.lcm_url},
                                  {"edges", h.graph.edges.size()},
                                  {"warm_started", h.warm_started},
                                  {"max_iterations", h.termination.max_iterations},
                                  {"dt", ResolveStep(h.dynamics, h.problem, h.graph).dt},
                                  {"round_timeout_ms", fp.negotiation.round_timeout_ms},
                                  {"datagrams_per_iteration", {{"minimum", d.minimum},
                                                               {"with_groups", d.with_groups},
                                                               {"without_groups", d.without_groups}}}}
                       .dump()
                << "\n";
      return ExitWith(ServiceExit::kOk);
    }
    LoadServiceKey(args, &fp, h.stations);
    AgentBus opened = OpenAgentBus(fp.lcm_url, fp.agent_groups, h.graph, h.stations, fp.channels);
    if (!opened.good) {
      std::cerr << "pev-grid: cannot open LCM at " << fp.lcm_url << "\n";
      return ExitWith(ServiceExit::kFailure);
    }
    opened.bus = SecureFleetBus(std::move(opened.bus), fp, h.stations);
    options.out_dir = args.out_dir;
    options.state_dir = args.state_dir;
    return ExitWith(RunGridSession(fp, *opened.bus, options).exit);
  });
}
