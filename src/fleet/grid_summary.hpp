#pragma once
// What one grid session did, as a value (on the model of Ceres' Solver::Summary): the
// negotiation, the plan, and, when pev-benchmark answered, the optimality figures against its
// x*, F*. ToJson is OUT/grid.json's body (before the inbox's message counts), which
// tools/run_horizon.sh folds into summary.json (docs/fleet.md "Fleet (one horizon over LCM)").
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fleet/negotiation_agent.hpp"
#include "fleet/plan_builder.hpp"
#include "pev/benchmark_t.hpp"
#include "charging/horizon/fleet_horizon.hpp"

namespace pevsched {

// The committed plan against pev-benchmark's optimum (core/problem/optimality_gap.hpp).
struct BenchmarkFigures {
  double f_star = 0.0;
  double relative_gap = 0.0;  // (F - F*) / |F*| of the committed plan
  std::string status;         // Ipopt's
  double ipopt_solve_s = 0.0;
  double x_gap_inf_kw = 0.0;  // the committed plan's distance to x*
  // The same before the projection onto the hard limits: what pev-sim's x_gap_inf measures.
  double negotiated_x_gap_inf_kw = 0.0;
  double negotiated_relative_gap = 0.0;
  // When the fleet first got within each relative gap ("1e-01" ... "1e-04"), by the grid's
  // clock from iteration 0, and at which iteration; levels never reached are left out.
  std::map<std::string, double> seconds_to_relative_gap;
  std::map<std::string, int64_t> iterations_to_relative_gap;
};

struct GridSummary {
  int64_t horizon = 0;
  int stations = 0;
  int64_t iterations = 0;
  bool warm_started = false;
  std::string criterion;           // termination.criterion
  int64_t result_iteration = 0;    // termination.iteration
  double result_time = 0.0;        // termination.time: result_iteration · dt
  bool committed = false;
  std::string reason;
  double balance_error_max = 0.0;
  double reconciliation_max_kw = 0.0;
  double projection_kw = 0.0, projection_total_kw = 0.0;
  std::vector<int> missing_stations;
  double f_final = 0.0;
  double negotiate_s = 0.0;
  int64_t repeats = 0;
  int stalls = 0;
  int64_t timed_out_rounds = 0;
  std::optional<BenchmarkFigures> benchmark;
  std::optional<double> iterations_per_s;  // when the grid's clock moved
  double epsilon_bound = 0.0;
  int exit_code = 0;

  nlohmann::json ToJson() const;
};

// The summary of horizon h's negotiation `r` and plan, with `benchmark` when it arrived.
GridSummary SummariseGrid(const FleetHorizon& h, const NegotiationResult& r, const PlanResult& plan,
                          double negotiate_s, const pev::benchmark_t* benchmark);

}  // namespace pevsched
