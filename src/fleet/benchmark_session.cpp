#include "fleet/benchmark_session.hpp"

#include <iostream>
#include <vector>

#include "centralised/ipopt_solver.hpp"
#include "protocol/problem_messages.hpp"

namespace pevsched {

BenchmarkReport RunBenchmarkSession(const FleetProcess& fp, Bus& bus, const BenchmarkSessionOptions& options) {
  const FleetHorizon& h = fp.horizon;
  const int n = h.stations, T = h.problem.slots;
  BenchmarkReport report;
  const InboxIdentity id = InboxFor(h, kBenchmarkSender);
  FleetInbox inbox(bus, fp.channels, id, fp.negotiation);
  auto finish = [&](ServiceExit code) {
    report.Close(code, inbox);
    return report;
  };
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
  // The benchmark starts first (launchers wait for the line above), so its clock starts when the
  // grid's first announcement arrives: a large fleet takes longer than the start-up timeout to
  // launch, and the grid itself waits that long for the stations from its own start.
  const bool announced = HandleUntil(bus, 3 * fp.negotiation.startup_timeout_ms,
                                     [&] { return inbox.LatestHorizon().has_value(); });
  if (!announced || !HandleUntil(bus, 2 * fp.negotiation.startup_timeout_ms, ready)) {
    std::cerr << "pev-benchmark: horizon " << h.horizon_id << " never started\n";
    return finish(ServiceExit::kNoHorizon);
  }
  const pev::horizon_t& a = *inbox.LatestHorizon();
  std::vector<pev::agent_problem_t> agents;
  for (int i = 0; i <= n; ++i) {
    const bool absent = i < n && !a.present[i];
    // An absent station holds x = 0 everywhere: its own cost (a valid one: the grid agent's
    // message, used here before, has gamma = 0) with every slot inactive.
    pev::agent_problem_t m = absent ? AgentProblemMessage(h.problem, h.x0, i) : *inbox.Problem(i);
    if (absent) {
      m.active.assign(T, 0);
      m.x0.assign(T, 0.0);
    }
    agents.push_back(m);
  }
  Problem problem;
  std::string error;
  if (!ProblemFromMessages(agents, a.available_kw, &problem, &error)) {
    std::cerr << "pev-benchmark: " << error << "\n";
    return finish(ServiceExit::kFailure);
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
  report.solved = true;
  report.f_star = sol.f_star;
  report.x_star = sol.x_star;
  report.stats = {{"f_star", sol.f_star}, {"status", msg.status}, {"solve_s", sol.solve_s}};
  WriteServiceStats(options.out_dir, "benchmark", inbox, report.stats.dump());
  return finish(sol.ok() ? ServiceExit::kOk : ServiceExit::kFailure);
}

}  // namespace pevsched
