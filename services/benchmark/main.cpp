// pev-benchmark: the Ipopt service. Collects the horizon's published agent problems, solves the
// same problem centrally and publishes x*, F*, the per-slot multipliers and the solve time.
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "centralised/ipopt_solver.hpp"
#include "config/config_error.hpp"
#include "fleet/fleet_process.hpp"
#include "fleet/problem_messages.hpp"
#include "fleet/service_cli.hpp"
#include "transport/lcm_bus.hpp"

using namespace pevsched;

int main(int argc, char** argv) {
  CLI::App app{"pev-benchmark: the centralised Ipopt optimum of one horizon, from the bus"};
  ServiceArgs args;
  AddServiceOptions(app, &args, false);
  return RunService("pev-benchmark", app, argc, argv, [&] {
    FleetProcess fp = LoadService(args);
    const FleetHorizon& h = fp.horizon;
    const int n = h.stations, T = h.problem.slots;
    LcmBus bus(fp.lcm_url);
    if (!bus.good()) return ExitWith(ServiceExit::kFailure);
    const InboxIdentity id{h.fleet_id, h.horizon_id, kBenchmarkSender, n + 1, T};
    FleetInbox inbox(bus, fp.channels, id, fp.negotiation);
    // Launchers wait for this line: problems published before we subscribed would be missed.
    std::cerr << "pev-benchmark: ready for horizon " << h.horizon_id << std::endl;
    // Wait for the start announcement: it says who takes part and carries P(t).
    auto ready = [&] {
      const auto& a = inbox.LatestHorizon();
      if (!a || a->start != 1) return false;
      for (int i = 0; i < n; ++i)
        if (a->present[i] && !inbox.Problem(i)) return false;
      return inbox.Problem(n) != nullptr;
    };
    if (!HandleUntil(bus, fp.negotiation.startup_timeout_ms, ready)) {
      std::cerr << "pev-benchmark: horizon " << h.horizon_id << " never started\n";
      return ExitWith(ServiceExit::kNoHorizon);
    }
    const pev::horizon_t& a = *inbox.LatestHorizon();
    std::vector<pev::agent_problem_t> agents;
    for (int i = 0; i <= n; ++i) {
      pev::agent_problem_t m = *inbox.Problem(i == n || a.present[i] ? i : n);
      if (i < n && !a.present[i]) {  // an absent station holds x = 0 everywhere
        m.family = pev::agent_problem_t::FAMILY_STATION;
        m.active.assign(T, 0);
      }
      agents.push_back(m);
    }
    Problem problem;
    std::string error;
    if (!ProblemFromMessages(agents, a.available_kw, &problem, &error)) {
      std::cerr << "pev-benchmark: " << error << "\n";
      return ExitWith(ServiceExit::kFailure);
    }
    const CentralisedSolution sol = SolveCentralised(problem, IpoptOptions{});
    pev::benchmark_t msg{};
    int64_t seq = 0;
    msg.header = MakeHeader(h, kBenchmarkSender, 0, &seq);
    msg.slots = T;
    msg.agents = n + 1;
    msg.f_star = sol.f_star;
    for (int i = 0; i <= n; ++i) msg.x_star.emplace_back(sol.x_star.row(i).data(), sol.x_star.row(i).data() + T);
    msg.lambda_star.assign(sol.lambda_star.data(), sol.lambda_star.data() + sol.lambda_star.size());
    msg.lambda_star.resize(T, 0.0);
    msg.status = ToString(sol.status);
    msg.solve_s = sol.solve_s;
    for (int rep = 0; rep < 3; ++rep) {  // repeated: the grid may still be negotiating
      if (rep > 0) msg.header.seq = seq++;
      PublishMessage(bus, fp.channels.benchmark, msg);
    }
    nlohmann::json stats = {{"f_star", sol.f_star}, {"status", msg.status}, {"solve_s", sol.solve_s}};
    WriteServiceStats(args.out_dir, "benchmark", inbox, stats.dump());
    return sol.ok() ? ExitWith(ServiceExit::kOk) : ExitWith(ServiceExit::kFailure);
  });
}
