#include "fleet/benchmark_session.hpp"

#include <iostream>
#include <optional>
#include <vector>

#include "centralised/ipopt_solver.hpp"
#include "fleet/fleet_publisher.hpp"
#include "protocol/problem_messages.hpp"

namespace pevsched {
namespace {

// The start announcement once every present agent's problem is in. The benchmark starts first
// (launchers wait for its ready line), so its clock starts when the grid's first announcement
// arrives: a large fleet takes longer than the start-up timeout to launch, and the grid itself
// waits that long for the stations from its own start.
std::optional<pev::horizon_t> AwaitProblems(const FleetProcess& fp, Bus& bus, const FleetInbox& inbox) {
  const int n = fp.horizon.stations;
  auto ready = [&] {
    const auto& a = inbox.LatestHorizon();
    if (!a || a->start != 1) return false;
    for (int i = 0; i < n; ++i)
      if (a->present[i] && !inbox.Problem(i)) return false;
    return inbox.Problem(n) != nullptr;
  };
  const bool announced = HandleUntil(bus, 3 * fp.negotiation.startup_timeout_ms,
                                     [&] { return inbox.LatestHorizon().has_value(); });
  // Then as long as the grid keeps announcing (it is still gathering stations) or problems come in.
  const auto arriving = [&] { return inbox.announcements_heard() + inbox.problems_in(); };
  if (!announced || !HandleWhileProgressing(bus, 2 * fp.negotiation.startup_timeout_ms, arriving, ready))
    return std::nullopt;
  return *inbox.LatestHorizon();
}

// The problem as published: every agent's agent_problem_t. An absent station holds x = 0
// everywhere: its own cost (a valid one: the grid agent's message, used here before, has
// gamma = 0) with every slot inactive.
bool CentralProblem(const FleetHorizon& h, const FleetInbox& inbox, const pev::horizon_t& a, Problem* problem,
                    std::string* error) {
  const int n = h.stations, T = h.problem.slots;
  std::vector<pev::agent_problem_t> agents;
  for (int i = 0; i <= n; ++i) {
    const bool absent = i < n && !a.present[i];
    pev::agent_problem_t m = absent ? AgentProblemMessage(h.problem, h.x0, i) : *inbox.Problem(i);
    if (absent) {
      m.active.assign(T, 0);
      m.x0.assign(T, 0.0);
    }
    agents.push_back(m);
  }
  return ProblemFromMessages(agents, a.available_kw, problem, error);
}

// benchmark_t: x*, F*, λ* (padded to T), Ipopt's status and solve time.
pev::benchmark_t OptimumMessage(const FleetHorizon& h, const CentralisedSolution& sol) {
  const int n = h.stations, T = h.problem.slots;
  pev::benchmark_t msg{};
  msg.slots = T;
  msg.agents = n + 1;
  msg.f_star = sol.f_star;
  for (int i = 0; i <= n; ++i) msg.x_star.emplace_back(sol.x_star.row(i).data(), sol.x_star.row(i).data() + T);
  msg.lambda_star.assign(sol.lambda_star.data(), sol.lambda_star.data() + sol.lambda_star.size());
  msg.lambda_star.resize(T, 0.0);
  msg.status = ToString(sol.status);
  msg.solve_s = sol.solve_s;
  return msg;
}

}  // namespace

BenchmarkReport RunBenchmarkSession(const FleetProcess& fp, Bus& bus, const BenchmarkSessionOptions& options) {
  const FleetHorizon& h = fp.horizon;
  BenchmarkReport report;
  FleetInbox inbox(bus, fp.channels, InboxFor(h, kBenchmarkSender), fp.negotiation);
  FleetPublisher publisher(bus, h.fleet_id, h.horizon_id, kBenchmarkSender);
  auto finish = [&](ServiceExit code) {
    report.Close(code, inbox);
    return report;
  };
  // Launchers wait for this line: problems published before we subscribed would be missed.
  std::cerr << "pev-benchmark: ready for horizon " << h.horizon_id << std::endl;
  const std::optional<pev::horizon_t> start = AwaitProblems(fp, bus, inbox);
  if (!start) {
    std::cerr << "pev-benchmark: horizon " << h.horizon_id << " never started\n";
    return finish(ServiceExit::kNoHorizon);
  }
  Problem problem;
  std::string error;
  if (!CentralProblem(h, inbox, *start, &problem, &error)) {
    std::cerr << "pev-benchmark: " << error << "\n";
    return finish(ServiceExit::kFailure);
  }
  const CentralisedSolution sol = SolveCentralised(problem, IpoptOptions{});
  pev::benchmark_t msg = OptimumMessage(h, sol);
  publisher.Publish(fp.channels.benchmark, &msg, 0, 3);  // repeated: the grid may still be negotiating
  report.solved = true;
  report.f_star = sol.f_star;
  report.x_star = sol.x_star;
  report.stats = {{"f_star", sol.f_star}, {"status", msg.status}, {"solve_s", sol.solve_s}};
  WriteServiceStats(options.out_dir, "benchmark", inbox, report.stats.dump());
  return finish(sol.ok() ? ServiceExit::kOk : ServiceExit::kFailure);
}

}  // namespace pevsched
