#include "fleet/grid_session.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <vector>

#include <fmt/format.h>

#include "core/dynamics/allocation_solver.hpp"
#include "core/problem/optimality_gap.hpp"
#include "fleet/problem_messages.hpp"
#include "io/output_dir.hpp"
#include "pev/horizon/fleet_builder.hpp"

namespace pevsched {

nlohmann::json PlanJson(const FleetHorizon& h, const PlanResult& plan) {
  std::vector<std::vector<double>> x;
  for (int i = 0; i < h.stations; ++i) x.emplace_back(plan.x.row(i).data(), plan.x.row(i).data() + h.problem.slots);
  nlohmann::json j = {{"horizon", h.horizon_id}, {"committed", plan.committed}, {"reason", plan.reason},
          {"balance_error_rel", plan.balance_error_rel}, {"projection_kw", plan.projection_kw},
          {"projection_total_kw", plan.projection_total_kw}, {"x_kw", x},
          {"s_kw", std::vector<double>(plan.x.row(h.stations).data(), plan.x.row(h.stations).data() + h.problem.slots)},
          {"available_kw", std::vector<double>(h.problem.b.data(), h.problem.b.data() + h.problem.slots)},
          {"missing_stations", plan.missing}};
  if (!h.cap_source.empty()) j["signal"] = HorizonSignalJson(h);  // grid.signals: openadr3
  return j;
}

namespace {

// The summary's optimality figures against the benchmark's x*, F* (core/problem/optimality_gap.hpp).
void AddBenchmarkFigures(const FleetHorizon& h, const NegotiationResult& r, const PlanResult& plan,
                         double f_final, const pev::benchmark_t& b, nlohmann::json* summary) {
  nlohmann::json& s = *summary;
  s["f_star"] = b.f_star;
  s["relative_gap"] = RelativeGap(f_final, b.f_star);
  s["benchmark_status"] = b.status;
  s["ipopt_solve_s"] = b.solve_s;
  // The committed plan's distance to x*, and the negotiated one's (before the projection onto
  // the hard limits), which is what pev-sim's x_gap_inf measures.
  s["x_gap_inf_kw"] = XGapInf(plan.x, b.x_star);
  s["negotiated_x_gap_inf_kw"] = XGapInf(plan.negotiated, b.x_star);
  s["negotiated_relative_gap"] = RelativeGap(TotalCost(h.problem, plan.negotiated), b.f_star);
  // When the fleet first got within each relative gap, by the grid's clock (from iteration 0).
  nlohmann::json to_gap = nlohmann::json::object(), it_gap = nlohmann::json::object();
  for (double level : {1e-1, 1e-2, 1e-3, 1e-4}) {
    const int64_t k = FirstIterationWithin(r.cost_by_iteration, b.f_star, level);
    if (k < 0) continue;
    to_gap[fmt::format("{:.0e}", level)] = r.seconds_by_iteration[static_cast<size_t>(k)];
    it_gap[fmt::format("{:.0e}", level)] = k;
  }
  s["seconds_to_relative_gap"] = to_gap;
  s["iterations_to_relative_gap"] = it_gap;
}

}  // namespace

GridReport RunGridSession(const FleetProcess& fp, Bus& bus, const GridSessionOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const FleetHorizon& h = fp.horizon;
  const int n = h.stations, self = n, T = h.problem.slots;
  GridReport report;
  const InboxIdentity id = InboxFor(h, self);
  FleetInbox inbox(bus, fp.channels, id, fp.negotiation);
  auto finish = [&](ServiceExit code) {
    report.Close(code, inbox);
    return report;
  };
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
    return finish(ServiceExit::kNoHorizon);
  }
  announce.start = 1;
  for (int r = 0; r < 3; ++r) {  // repeated: a lost start costs a station the whole horizon
    announce.header = MakeHeader(h, self, 0, &seq_horizon);
    PublishMessage(bus, fp.channels.horizon, announce);
  }
  std::vector<int8_t> present(announce.present.begin(), announce.present.end());
  present.push_back(1);

  NegotiationAgent agent(h, self, bus, inbox, fp.channels, fp.negotiation);
  report.negotiation = agent.Run(present);
  report.negotiated = true;
  const NegotiationResult& r = report.negotiation;
  const double negotiate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Tell stations that missed the grid's last gradient that negotiation is over, and keep
  // telling them (its final decision and a pending plan) while the allocations come in.
  pev::plan_t pending{};
  pending.slots = T;
  pending.stations = n;
  pending.x.assign(n, std::vector<double>(T, 0.0));
  pending.s.assign(T, 0.0);
  pending.committed = pev::plan_t::PENDING;
  pending.reason = "collecting allocations";
  RetryTimer pending_retry(50);
  auto allocations_in = [&] {
    if (pending_retry.Due()) {
      pending.header = MakeHeader(h, self, r.iterations, &seq_plan);
      PublishMessage(bus, fp.channels.plan, pending);
      agent.RepeatOwn();
    }
    for (int i = 0; i < n; ++i)
      if (present[i] && !inbox.Allocation(i)) return false;
    return true;
  };
  HandleUntil(bus, fp.negotiation.round_timeout_ms * 4 + 1000, allocations_in);
  report.plan = BuildPlan(h, inbox, r);
  const PlanResult& plan = report.plan;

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
  // Stations resend their allocation until they hear the plan: answer every late one (at most
  // every 100 ms) while waiting for the benchmark, and then until they are quiet.
  auto publish_plan = [&] {
    msg.header = MakeHeader(h, self, r.iterations, &seq_plan);
    PublishMessage(bus, fp.channels.plan, msg);
  };
  for (int rep = 0; rep < 5; ++rep) {
    publish_plan();
    HandleUntil(bus, 40, [] { return false; });
  }
  int64_t answered = inbox.allocations_heard();
  RetryTimer plan_retry(100);
  auto answer_late = [&] {
    if (inbox.allocations_heard() != answered && plan_retry.Due()) {
      answered = inbox.allocations_heard();
      publish_plan();
    }
  };
  // The benchmark's optimum, for the summary (it may still be solving).
  HandleUntil(bus, options.benchmark_wait_ms, [&] {
    answer_late();
    return inbox.Benchmark().has_value();
  });
  publish_plan();
  // Quiet for longer than a station's retry period (100 ms), or 3 s at most.
  for (int64_t before = -1, round = 0; before != inbox.allocations_heard() && round < 20; ++round) {
    before = inbox.allocations_heard();
    HandleUntil(bus, 150, [&] {
      answer_late();
      return false;
    });
  }

  const double f_final = TotalCost(h.problem, plan.x);
  nlohmann::json& summary = report.stats;
  summary = {
      {"horizon", h.horizon_id}, {"stations", n}, {"iterations", r.iterations}, {"warm_started", h.warm_started},
      {"termination", {{"criterion", r.criterion}, {"iteration", r.result_iteration},
                       {"time", static_cast<double>(r.result_iteration) * h.dynamics.dt}}},
      {"committed", plan.committed}, {"reason", plan.reason},
      {"balance_error_max", plan.balance_error_rel}, {"reconciliation_max_kw", plan.reconciliation_max},
      {"projection_kw", plan.projection_kw}, {"projection_total_kw", plan.projection_total_kw},
      {"missing_stations", plan.missing}, {"f_final", f_final}, {"negotiate_s", negotiate_s},
      {"repeats", r.repeats}, {"stalls", r.stalls}, {"timed_out_rounds", r.timed_out_rounds}};
  if (const auto& b = inbox.Benchmark()) AddBenchmarkFigures(h, r, plan, f_final, *b, &summary);
  if (!r.seconds_by_iteration.empty() && r.seconds_by_iteration.back() > 0)
    summary["iterations_per_s"] = static_cast<double>(r.iterations) / r.seconds_by_iteration.back();
  summary["epsilon_bound"] = EpsilonBound(h.problem, h.graph, h.dynamics.dt);
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    WriteFileAtomic(std::filesystem::path(options.out_dir) / "plan.json", PlanJson(h, plan).dump(1) + "\n");
  }
  // The MPC state: the plan in force for slot k. A failed horizon leaves the previous file.
  if (plan.committed) {
    std::filesystem::create_directories(options.state_dir);
    WriteFileAtomic(std::filesystem::path(options.state_dir) / "grid.json", PlanJson(h, plan).dump(1) + "\n");
  }
  const ServiceExit code = plan.committed ? ServiceExit::kOk : ServiceExit::kNotCommitted;
  summary["exit_code"] = static_cast<int>(code);
  WriteServiceStats(options.out_dir, "grid", inbox, summary.dump());
  return finish(code);
}

}  // namespace pevsched
