#pragma once
// pev-sim's engine: one instance, its centralised optimum, and every configured dynamics run,
// with the trajectories the outputs and plots need.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "centralised/ipopt_solver.hpp"
#include "config/sim_config.hpp"
#include "core/dynamics/allocation_solver.hpp"
#include "core/graph/graph.hpp"
#include "core/problem/problem.hpp"

namespace pevsched {

struct TrajectoryRow {
  int64_t iteration;
  double time;
  double cost;
  double residual;           // F - F*
  double relative_residual;  // (F - F*) / |F*|
  double balance_error;      // relative, see BalanceErrorRel
  double spread;             // true gradient spread
};

// Relative residual levels reported in summary.json: 1e-1 ... 1e-6.
std::vector<double> ResidualLevels();

struct RunResult {
  RunSpec spec;
  AllocationSummary summary;
  std::vector<TrajectoryRow> trajectory;
  std::vector<int64_t> state_iterations;      // when states were recorded
  std::vector<std::vector<double>> states;    // slot 0 of every agent, per recorded iteration
  std::map<double, double> time_to_residual;  // level -> first time |F-F*| <= level |F*|
  std::map<double, int64_t> iterations_to_residual;
  double final_relative_residual = 0.0;
  double x_gap_inf = 0.0;  // max_i,t |x - x*| at the result
  double wall_s = 0.0;
};

struct ExperimentResult {
  Problem problem;
  Graph graph;
  CentralisedSolution optimum;
  std::vector<RunResult> runs;
};

// Called with (run index, iteration) now and then, for progress displays.
using ProgressFn = std::function<void(size_t run, int64_t iteration)>;

// Called once each run has finished, with everything so far (the optimum, and runs 0..index),
// so a long experiment reports as it goes.
using RunDoneFn = std::function<void(const ExperimentResult& so_far, size_t index)>;

// Builds the instance and network, solves with Ipopt, then runs each dynamics. Returns false
// with *error when the pieces do not fit (bad graph, invalid options).
bool RunExperiment(const SimConfig& config, const ProgressFn& progress, ExperimentResult* result,
                   std::string* error, const RunDoneFn& run_done = {});

}  // namespace pevsched
