#include "day/baselines.hpp"

#include <chrono>
#include <limits>

#include "core/problem/hard_limits.hpp"
#include "charging/state/charging.hpp"
#include "charging/horizon/fleet_builder.hpp"

namespace pevsched {

DaySchedule RunUncontrolled(const FleetInputs& in, int64_t k0, int64_t k1) {
  const std::vector<double> flat_out(in.config.stations, std::numeric_limits<double>::infinity());
  return ApplyDay(in, k0, k1, [&](int64_t, const std::vector<double>&) { return flat_out; });
}

CentralisedMpcRun RunCentralisedMpc(const FleetInputs& in, int64_t k0, int64_t k1, const IpoptOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  CentralisedMpcRun run;
  const int n = in.config.stations;
  int64_t plan_from = -1;  // the plan in force: horizon plan_from's x*
  AgentMatrix plan;
  auto planner = [&](int64_t k, const std::vector<double>& delivered) {
    FleetState state;
    state.next_slot = k;
    state.delivered_kwh = delivered;
    const FleetHorizon h = BuildFleetHorizon(in.config, in.data, in.sessions, state, k);
    const CentralisedSolution sol = SolveCentralised(h.problem, options);
    ++run.horizons;
    run.ipopt_solve_s += sol.solve_s;
    if (sol.ok()) {
      // Committed as pev-grid commits: projected onto the hard limits.
      plan = sol.x_star;
      ProjectOntoHardLimits(h.problem, n, &plan);
      plan_from = k;
    } else {
      ++run.horizons_failed;
    }
    std::vector<double> planned(n, 0.0);
    const int64_t t = k - plan_from;
    if (plan_from >= 0 && t < plan.cols())
      for (int i = 0; i < n; ++i) planned[i] = plan(i, t);
    return planned;
  };
  run.schedule = ApplyDay(in, k0, k1, planner);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

OfflineRun RunOffline(const FleetInputs& in, const DayProblem& day, const IpoptOptions& options) {
  OfflineRun run;
  run.solution = SolveCentralised(day.problem, options);
  const int64_t k1 = day.first_slot + day.problem.slots - 1;
  run.schedule = ApplyDay(in, day.first_slot, k1, [&](int64_t k, const std::vector<double>&) {
    return run.solution.ok() ? PlannedByStation(day, in, run.solution.x_star, k)
                             : std::vector<double>(in.config.stations, 0.0);
  });
  return run;
}

}  // namespace pevsched
