#include "sim/experiment.hpp"

#include "core/problem/optimality_gap.hpp"

#include <chrono>
#include <cmath>

#include "core/problem/paper_instance.hpp"

namespace pevsched {

std::vector<double> ResidualLevels() { return {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6}; }

namespace {

RunResult RunOne(const SimConfig& config, const ExperimentResult& ex, const EdgeSchedule& schedule,
                 const NoiseModel& noise, const AgentMatrix& x0, size_t index,
                 const ProgressFn& progress) {
  RunResult run;
  run.spec = config.runs[index];
  const double f_star = ex.optimum.f_star;
  const bool keep_states = ex.problem.agents() <= config.output.states_max_agents;
  const std::vector<double> levels = ResidualLevels();

  auto observe = [&](const IterationView& v) {
    const double cost = TotalCost(ex.problem, v.x);
    for (double level : levels)
      if (WithinRelativeGap(cost, f_star, level) && !run.iterations_to_residual.count(level)) {
        run.iterations_to_residual[level] = v.iteration;
        run.time_to_residual[level] = v.time;
      }
    if (v.iteration % config.output.record_every != 0) return;
    run.trajectory.push_back({v.iteration, v.time, cost, cost - f_star, RelativeGap(cost, f_star),
                              BalanceErrorRel(ex.problem, v.x), GradientSpread(ex.problem, v.z)});
    if (keep_states) {
      std::vector<double> s(ex.problem.agents());
      for (int i = 0; i < ex.problem.agents(); ++i) s[i] = v.x(i, 0);
      run.state_iterations.push_back(v.iteration);
      run.states.push_back(std::move(s));
    }
    if (progress && v.iteration % 256 == 0) progress(index, v.iteration);
  };

  AllocationSolver solver(ex.problem, ex.graph, schedule, noise, run.spec.dynamics,
                          config.termination);
  const auto start = std::chrono::steady_clock::now();
  run.summary = solver.Solve(x0, observe);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.final_relative_residual = RelativeGap(run.summary.cost, f_star);
  run.x_gap_inf = (run.summary.x - ex.optimum.x_star).cwiseAbs().maxCoeff();
  return run;
}

}  // namespace

bool RunExperiment(const SimConfig& config, const ProgressFn& progress, ExperimentResult* ex,
                   std::string* error, const RunDoneFn& run_done) {
  // A PEV horizon comes built (its own graph with the grid hub, schedule and feasible x0:
  // s = P, x = 0); the paper's instances start from the equal share.
  EdgeSchedule schedule;
  AgentMatrix x0;
  if (config.built) {
    ex->problem = config.built->problem;
    ex->graph = config.built->graph;
    schedule = config.built->schedule;
    x0 = config.built->x0;
    if (!ex->problem.IsValid(error)) return false;
  } else {
    ex->problem = MakeQuadraticBoxInstance(config.instance);
    if (!ex->problem.IsValid(error)) return false;
    if (!MakeGraph(config.graph, &ex->graph, error)) return false;
    schedule = EdgeSchedule(ex->graph, config.schedule);
    x0 = EqualShareStart(ex->problem);
  }
  const NoiseModel noise(config.noise);

  for (const RunSpec& spec : config.runs) {
    AllocationSolver check(ex->problem, ex->graph, schedule, noise, spec.dynamics,
                           config.termination);
    if (!check.IsValid(error)) {
      *error = spec.label + ": " + *error;
      return false;
    }
  }

  IpoptOptions ipopt;
  ipopt.tolerance = config.ipopt_tolerance;
  ex->optimum = SolveCentralised(ex->problem, ipopt);
  if (!ex->optimum.ok()) {
    *error = "Ipopt failed: " + ex->optimum.BriefReport();
    return false;
  }
  ex->runs.clear();
  for (size_t r = 0; r < config.runs.size(); ++r) {
    ex->runs.push_back(RunOne(config, *ex, schedule, noise, x0, r, progress));
    if (run_done) run_done(*ex, r);
  }
  return true;
}

}  // namespace pevsched
