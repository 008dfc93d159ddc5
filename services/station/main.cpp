// pev-station: one charging station for one horizon. Loads the fleet config and its state,
// publishes its problem, negotiates with its neighbours over LCM, publishes its allocation,
// applies the committed plan to its state and exits (docs/fleet.md "Fleet (one horizon over LCM)" lists the exit codes). The
// horizon itself is RunStationSession (src/fleet/station_session.hpp); this parses the command
// line and opens the bus.
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "config/config_error.hpp"
#include "fleet/fleet_auth.hpp"
#include "fleet/fleet_groups.hpp"
#include "fleet/fleet_process.hpp"
#include "fleet/lying_bus.hpp"
#include "fleet/service_cli.hpp"
#include "fleet/station_session.hpp"

using namespace pevsched;

int main(int argc, char** argv) {
  CLI::App app{"pev-station: one charging station negotiating one MPC horizon over LCM"};
  ServiceArgs args;
  int station = -1;
  AddServiceOptions(app, &args, true);
  app.add_option("--station", station, "this station's index, 0..n-1")->required();
  double lie = 1.0;
  app.add_option("--test-lie", lie, "tests only: scale the z of its gradients and its fluxes by this after computing "
                                    "them (an insider lying on its own edges, docs/security.md)");
  return RunService("pev-station", app, argc, argv, [&] {
    FleetProcess fp = LoadService(args);
    const FleetHorizon& h = fp.horizon;
    if (station < 0 || station >= h.stations)
      throw ConfigError("--station", 0, "station", fmt::format("expected 0..{}", h.stations - 1));
    LoadServiceKey(args, &fp, station);
    AgentBus opened = OpenAgentBus(fp.lcm_url, fp.agent_groups, h.graph, station, fp.channels);
    if (!opened.good) {
      std::cerr << "pev-station: cannot open LCM at " << fp.lcm_url << "\n";
      return ExitWith(ServiceExit::kFailure);
    }
    opened.bus = SecureFleetBus(std::move(opened.bus), fp, station);
    const StationSessionOptions options{station, args.out_dir, args.state_dir};
    if (lie != 1.0) {
      LyingBus liar(*opened.bus, fp.channels, lie);
      return ExitWith(RunStationSession(fp, liar, options).exit);
    }
    return ExitWith(RunStationSession(fp, *opened.bus, options).exit);
  });
}
