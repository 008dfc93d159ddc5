// pev-benchmark: the Ipopt service. Collects the horizon's published agent problems, solves the
// same problem centrally and publishes x*, F*, the per-slot multipliers and the solve time. The
// horizon itself is RunBenchmarkSession (src/fleet/benchmark_session.hpp); this parses the
// command line and opens the bus.
#include <CLI/CLI.hpp>

#include "fleet/benchmark_session.hpp"
#include "fleet/fleet_process.hpp"
#include "fleet/service_cli.hpp"
#include "transport/lcm_bus.hpp"

using namespace pevsched;

int main(int argc, char** argv) {
  CLI::App app{"pev-benchmark: the centralised Ipopt optimum of one horizon, from the bus"};
  ServiceArgs args;
  AddServiceOptions(app, &args, false);
  return RunService("pev-benchmark", app, argc, argv, [&] {
    FleetProcess fp = LoadService(args);
    LoadServiceKey(args, &fp, fp.horizon.stations);  // the grid operator's: the grid's file
    auto lcm = std::make_unique<LcmBus>(fp.lcm_url);
    if (!lcm->good()) return ExitWith(ServiceExit::kFailure);
    const std::unique_ptr<Bus> bus = SecureFleetBus(std::move(lcm), fp, kBenchmarkSender);
    return ExitWith(RunBenchmarkSession(fp, *bus, BenchmarkSessionOptions{args.out_dir}).exit);
  });
}
