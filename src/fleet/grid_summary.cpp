#include "fleet/grid_summary.hpp"

#include <fmt/format.h>

#include "core/dynamics/allocation_solver.hpp"
#include "core/problem/optimality_gap.hpp"
#include "fleet/fleet_process.hpp"

namespace pevsched {
namespace {

BenchmarkFigures FiguresAgainst(const FleetHorizon& h, const NegotiationResult& r, const PlanResult& plan,
                                double f_final, const pev::benchmark_t& b) {
  BenchmarkFigures fig;
  fig.f_star = b.f_star;
  fig.relative_gap = RelativeGap(f_final, b.f_star);
  fig.status = b.status;
  fig.ipopt_solve_s = b.solve_s;
  fig.x_gap_inf_kw = XGapInf(plan.x, b.x_star);
  fig.negotiated_x_gap_inf_kw = XGapInf(plan.negotiated, b.x_star);
  fig.negotiated_relative_gap = RelativeGap(TotalCost(h.problem, plan.negotiated), b.f_star);
  for (double level : {1e-1, 1e-2, 1e-3, 1e-4}) {
    const int64_t k = FirstIterationWithin(r.cost_by_iteration, b.f_star, level);
    if (k < 0) continue;
    const std::string key = fmt::format("{:.0e}", level);
    fig.seconds_to_relative_gap[key] = r.seconds_by_iteration[static_cast<size_t>(k)];
    fig.iterations_to_relative_gap[key] = k;
  }
  return fig;
}

void AddBenchmark(const BenchmarkFigures& b, nlohmann::json* out) {
  nlohmann::json& s = *out;
  s["f_star"] = b.f_star;
  s["relative_gap"] = b.relative_gap;
  s["benchmark_status"] = b.status;
  s["ipopt_solve_s"] = b.ipopt_solve_s;
  s["x_gap_inf_kw"] = b.x_gap_inf_kw;
  s["negotiated_x_gap_inf_kw"] = b.negotiated_x_gap_inf_kw;
  s["negotiated_relative_gap"] = b.negotiated_relative_gap;
  s["seconds_to_relative_gap"] = nlohmann::json::object();
  s["iterations_to_relative_gap"] = nlohmann::json::object();
  for (const auto& [level, seconds] : b.seconds_to_relative_gap) s["seconds_to_relative_gap"][level] = seconds;
  for (const auto& [level, k] : b.iterations_to_relative_gap) s["iterations_to_relative_gap"][level] = k;
}

}  // namespace

nlohmann::json GridSummary::ToJson() const {
  nlohmann::json s = {
      {"horizon", horizon}, {"stations", stations}, {"iterations", iterations}, {"warm_started", warm_started},
      {"termination", {{"criterion", criterion}, {"iteration", result_iteration}, {"time", result_time}}},
      {"committed", committed}, {"reason", reason},
      {"balance_error_max", balance_error_max}, {"reconciliation_max_kw", reconciliation_max_kw},
      {"projection_kw", projection_kw}, {"projection_total_kw", projection_total_kw},
      {"missing_stations", missing_stations}, {"f_final", f_final}, {"negotiate_s", negotiate_s},
      {"repeats", repeats}, {"stalls", stalls}, {"timed_out_rounds", timed_out_rounds},
      {"epsilon_bound", epsilon_bound}, {"exit_code", exit_code}};
  if (benchmark) AddBenchmark(*benchmark, &s);
  if (iterations_per_s) s["iterations_per_s"] = *iterations_per_s;
  return s;
}

GridSummary SummariseGrid(const FleetHorizon& h, const NegotiationResult& r, const PlanResult& plan,
                          double negotiate_s, const pev::benchmark_t* benchmark) {
  GridSummary s;
  s.horizon = h.horizon_id;
  s.stations = h.stations;
  s.iterations = r.iterations;
  s.warm_started = h.warm_started;
  s.criterion = r.criterion;
  s.result_iteration = r.result_iteration;
  s.result_time = r.step.Time(r.result_iteration);
  s.committed = plan.committed;
  s.reason = plan.reason;
  s.balance_error_max = plan.balance_error_rel;
  s.reconciliation_max_kw = plan.reconciliation_max;
  s.projection_kw = plan.projection_kw;
  s.projection_total_kw = plan.projection_total_kw;
  s.missing_stations = plan.missing;
  s.f_final = TotalCost(h.problem, plan.x);
  s.negotiate_s = negotiate_s;
  s.repeats = r.repeats;
  s.stalls = r.stalls;
  s.timed_out_rounds = r.timed_out_rounds;
  if (benchmark) s.benchmark = FiguresAgainst(h, r, plan, s.f_final, *benchmark);
  if (!r.seconds_by_iteration.empty() && r.seconds_by_iteration.back() > 0)
    s.iterations_per_s = static_cast<double>(r.iterations) / r.seconds_by_iteration.back();
  s.epsilon_bound = EpsilonBound(h.problem, h.graph, r.step.dt);
  s.exit_code = ExitWith(plan.committed ? ServiceExit::kOk : ServiceExit::kNotCommitted);
  return s;
}

}  // namespace pevsched
