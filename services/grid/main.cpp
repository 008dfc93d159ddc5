// pev-grid: the aggregator for one horizon. Announces it (P(t), seed), plays the grid agent,
// decides termination for the fleet, collects the allocations, verifies the balance, commits
// the plan for slot k and writes the MPC state (README "Fleet").
#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/config_error.hpp"
#include "fleet/fleet_process.hpp"
#include "fleet/negotiation_agent.hpp"
#include "fleet/plan_builder.hpp"
#include "fleet/problem_messages.hpp"
#include "fleet/service_cli.hpp"
#include "io/output_dir.hpp"
#include "fleet/fleet_groups.hpp"

using namespace pevsched;

namespace {

struct Args : ServiceArgs {
  int benchmark_wait_ms = 30000;
};

nlohmann::json PlanJson(const FleetHorizon& h, const PlanResult& plan) {
  std::vector<std::vector<double>> x;
  for (int i = 0; i < h.stations; ++i) x.emplace_back(plan.x.row(i).data(), plan.x.row(i).data() + h.problem.slots);
  return {{"horizon", h.horizon_id}, {"committed", plan.committed}, {"reason", plan.reason},
          {"balance_error_rel", plan.balance_error_rel}, {"projection_kw", plan.projection_kw},
          {"projection_total_kw", plan.projection_total_kw}, {"x_kw", x},
          {"s_kw", std::vector<double>(plan.x.row(h.stations).data(), plan.x.row(h.stations).data() + h.problem.slots)},
          {"available_kw", std::vector<double>(h.problem.b.data(), h.problem.b.data() + h.problem.slots)},
          {"missing_stations", plan.missing}};
}

int Run(const Args& args, FleetProcess& fp) {
  const auto start = std::chrono::steady_clock::now();
  FleetHorizon& h = fp.horizon;
  const int n = h.stations, self = n, T = h.problem.slots;
  AgentBus opened = OpenAgentBus(fp.lcm_url, fp.agent_groups, h.graph, self, fp.channels);
  if (!opened.good) {
    std::cerr << "pev-grid: cannot open LCM at " << fp.lcm_url << "\n";
    return ExitWith(ServiceExit::kFailure);
  }
  Bus& bus = *opened.bus;
  const InboxIdentity id{h.fleet_id, h.horizon_id, self, n + 1, T};
  FleetInbox inbox(bus, fp.channels, id, fp.negotiation);
  int64_t seq_horizon = 0, seq_problem = 0, seq_plan = 0;

  pev::horizon_t announce{};
  announce.slots = T;
  announce.available_kw.assign(h.problem.b.data(), h.problem.b.data() + T);
  announce.seed = static_cast<int64_t>(h.seed);
  announce.stations = n;
  announce.config_hash = static_cast<int64_t>(h.config_hash);
  announce.start = 0;
  announce.present.assign(n, 0);
  pev::agent_problem_t own = AgentProblemMessage(h.problem, h.x0, self);
  RetryTimer announce_retry(100);
  auto all_in = [&] {
    if (announce_retry.Due()) {
      announce.header = MakeHeader(h, self, 0, &seq_horizon);
      PublishMessage(bus, fp.channels.horizon, announce);
      own.header = MakeHeader(h, self, 0, &seq_problem);
      PublishMessage(bus, fp.channels.problem, own);
    }
    for (int i = 0; i < n; ++i)
      if (!inbox.Problem(i)) return false;
    return true;
  };
  HandleUntil(bus, fp.negotiation.startup_timeout_ms, all_in);
  int present_count = 0;
  for (int i = 0; i < n; ++i) present_count += (announce.present[i] = inbox.Problem(i) ? 1 : 0);
  if (present_count == 0) {
    std::cerr << "pev-grid: no station answered horizon " << h.horizon_id << "\n";
    return ExitWith(ServiceExit::kNoHorizon);
  }
  announce.start = 1;
  for (int r = 0; r < 3; ++r) {  // repeated: a lost start costs a station the whole horizon
    announce.header = MakeHeader(h, self, 0, &seq_horizon);
    PublishMessage(bus, fp.channels.horizon, announce);
  }
  std::vector<int8_t> present(announce.present.begin(), announce.present.end());
  present.push_back(1);

  NegotiationAgent agent(h, self, bus, inbox, fp.channels, fp.negotiation);
  const NegotiationResult r = agent.Run(present);
  const double negotiate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Tell stations that missed the grid's last gradient that negotiation is over.
  {
    pev::plan_t pending{};
    pending.slots = T;
    pending.stations = n;
    pending.x.assign(n, std::vector<double>(T, 0.0));
    pending.s.assign(T, 0.0);
    pending.committed = pev::plan_t::PENDING;
    pending.reason = "collecting allocations";
    for (int rep = 0; rep < 3; ++rep) {
      pending.header = MakeHeader(h, self, r.iterations, &seq_plan);
      PublishMessage(bus, fp.channels.plan, pending);
    }
  }
  auto allocations_in = [&] {
    for (int i = 0; i < n; ++i)
      if (present[i] && !inbox.Allocation(i)) return false;
    return true;
  };
  HandleUntil(bus, fp.negotiation.round_timeout_ms * 4 + 1000, allocations_in);
  const PlanResult plan = BuildPlan(h, inbox, r);

  pev::plan_t msg{};
  msg.slots = T;
  msg.stations = n;
  for (int i = 0; i < n; ++i) msg.x.emplace_back(plan.x.row(i).data(), plan.x.row(i).data() + T);
  msg.s.assign(plan.x.row(n).data(), plan.x.row(n).data() + T);
  msg.balance_error_rel = plan.balance_error_rel;
  msg.projection_kw = plan.projection_kw;
  msg.projection_total_kw = plan.projection_total_kw;
  msg.committed = plan.committed ? 1 : 0;
  msg.reason = plan.reason;
  // Stations resend their allocation until they hear the plan; keep answering for a while.
  auto publish_plan = [&] {
    msg.header = MakeHeader(h, self, r.iterations, &seq_plan);
    PublishMessage(bus, fp.channels.plan, msg);
  };
  for (int rep = 0; rep < 5; ++rep) {
    publish_plan();
    HandleUntil(bus, 40, [] { return false; });
  }

  // The benchmark's optimum, for the summary (it may still be solving).
  HandleUntil(bus, args.benchmark_wait_ms, [&] { return inbox.Benchmark().has_value(); });
  publish_plan();

  const double f_final = TotalCost(h.problem, plan.x);
  nlohmann::json summary = {
      {"horizon", h.horizon_id}, {"stations", n}, {"iterations", r.iterations}, {"warm_started", h.warm_started},
      {"termination", {{"criterion", r.criterion}, {"iteration", r.result_iteration},
                       {"time", static_cast<double>(r.result_iteration) * h.dynamics.dt}}},
      {"committed", plan.committed}, {"reason", plan.reason},
      {"balance_error_max", plan.balance_error_rel}, {"reconciliation_max_kw", plan.reconciliation_max},
      {"projection_kw", plan.projection_kw}, {"projection_total_kw", plan.projection_total_kw},
      {"missing_stations", plan.missing}, {"f_final", f_final}, {"negotiate_s", negotiate_s}};
  if (const auto& b = inbox.Benchmark()) {
    summary["f_star"] = b->f_star;
    summary["relative_gap"] = (f_final - b->f_star) / std::max(std::fabs(b->f_star), 1e-12);
    summary["benchmark_status"] = b->status;
    summary["ipopt_solve_s"] = b->solve_s;
    // The committed plan's distance to x*, and the negotiated one's (before the projection onto
    // the hard limits), which is what pev-sim's x_gap_inf measures.
    auto x_gap = [&](const AgentMatrix& x) {
      double gap = 0.0;
      for (int i = 0; i <= n; ++i)
        for (int t = 0; t < T; ++t) gap = std::max(gap, std::fabs(x(i, t) - b->x_star[i][t]));
      return gap;
    };
    summary["x_gap_inf_kw"] = x_gap(plan.x);
    summary["negotiated_x_gap_inf_kw"] = x_gap(plan.negotiated);
    summary["negotiated_relative_gap"] =
        (TotalCost(h.problem, plan.negotiated) - b->f_star) / std::max(std::fabs(b->f_star), 1e-12);
    // When the fleet first got within each relative gap, by the grid's clock (from iteration 0).
    nlohmann::json to_gap = nlohmann::json::object(), it_gap = nlohmann::json::object();
    for (double level : {1e-1, 1e-2, 1e-3, 1e-4}) {
      for (size_t k = 0; k < r.cost_by_iteration.size(); ++k) {
        if (std::fabs(r.cost_by_iteration[k] - b->f_star) <= level * std::fabs(b->f_star)) {
          to_gap[fmt::format("{:.0e}", level)] = r.seconds_by_iteration[k];
          it_gap[fmt::format("{:.0e}", level)] = k;
          break;
        }
      }
    }
    summary["seconds_to_relative_gap"] = to_gap;
    summary["iterations_to_relative_gap"] = it_gap;
  }
  if (!r.seconds_by_iteration.empty() && r.seconds_by_iteration.back() > 0)
    summary["iterations_per_s"] = static_cast<double>(r.iterations) / r.seconds_by_iteration.back();
  summary["epsilon_bound"] = h.dynamics.dt / (2.0 * h.problem.a.minCoeff()) * h.graph.MaxWeightedDegree();
  if (!args.out_dir.empty()) {
    std::filesystem::create_directories(args.out_dir);
    WriteFileAtomic(std::filesystem::path(args.out_dir) / "plan.json", PlanJson(h, plan).dump(1) + "\n");
  }
  // The MPC state: the plan in force for slot k. A failed horizon leaves the previous file.
  if (plan.committed) {
    std::filesystem::create_directories(args.state_dir);
    WriteFileAtomic(std::filesystem::path(args.state_dir) / "grid.json", PlanJson(h, plan).dump(1) + "\n");
  }
  const ServiceExit code = plan.committed ? ServiceExit::kOk : ServiceExit::kNotCommitted;
  summary["exit_code"] = static_cast<int>(code);
  WriteServiceStats(args.out_dir, "grid", inbox, summary.dump());
  return ExitWith(code);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pev-grid: the aggregator and grid agent of one MPC horizon"};
  Args args;
  AddServiceOptions(app, &args, true);
  app.add_option("--benchmark-wait-ms", args.benchmark_wait_ms, "wait this long for pev-benchmark's optimum");
  bool describe = false;
  app.add_flag("--describe", describe, "print the horizon's size as JSON and exit");
  return RunService("pev-grid", app, argc, argv, [&] {
    FleetProcess fp = LoadService(args);
    if (describe) {
      std::cout << nlohmann::json{{"stations", fp.horizon.stations}, {"slots", fp.horizon.problem.slots},
                                  {"horizon", fp.horizon.horizon_id}, {"lcm_url", fp.lcm_url}}.dump() << "\n";
      return ExitWith(ServiceExit::kOk);
    }
    return Run(args, fp);
  });
}
