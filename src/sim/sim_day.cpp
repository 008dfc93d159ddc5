#include "sim/sim_day.hpp"

#include "core/problem/optimality_gap.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "centralised/ipopt_solver.hpp"
#include "core/dynamics/allocation_solver.hpp"
#include "core/problem/hard_limits.hpp"
#include "io/output_dir.hpp"
#include "charging/horizon/fleet_builder.hpp"
#include "charging/state/station_state.hpp"

namespace pevsched {

std::vector<SimDayHorizon> RunSimulatedDay(const FleetInputs& in, int64_t k0, int64_t k1, const std::string& state_dir,
                                           const std::function<void(const SimDayHorizon&)>& progress) {
  const FleetConfig& c = in.config;
  const int n = c.stations;
  std::filesystem::create_directories(state_dir);
  std::vector<SimDayHorizon> out;
  // Each station's file is read once, at the start (a state directory that already holds
  // horizons, checked as pev-station checks it); after that the day runs on the states in
  // memory, which are what the files would hold (SaveStationStates writes every double so that
  // it reads back exactly): reading 40 files back each horizon took more of the day's wall time
  // than the negotiation itself.
  std::vector<StationState> stations = LoadStationStates(state_dir, in.sessions, c.station_specs);
  for (int64_t k = k0; k <= k1; ++k) {
    const auto start = std::chrono::steady_clock::now();
    const FleetState state = FleetStateOf(stations, in.sessions, k);
    FleetHorizon h;
    std::string error;
    if (!BuildFleetHorizon(c, in.data, in.sessions, state, k, &h, &error))
      throw std::runtime_error("horizon " + std::to_string(k) + ": " + error);
    const AllocationSolver solver(h);
    if (!solver.IsValid(&error)) throw std::runtime_error("horizon " + std::to_string(k) + ": " + error);
    const AllocationSummary summary = solver.Solve(h.x0);

    SimDayHorizon row;
    row.horizon = k;
    row.warm_started = h.warm_started;
    row.iterations = summary.iterations;
    row.criterion = ToString(summary.criterion);
    AgentMatrix plan = summary.x;
    const bool finite = plan.allFinite();
    if (finite) row.projection_kw = ProjectOntoHardLimits(h.problem, n, &plan).moved_kw;
    row.balance_error_rel = finite ? BalanceErrorRel(h.problem, plan) : INFINITY;
    const bool committed = finite && row.balance_error_rel <= 1e-9;
    row.committed = committed;
    row.f_final = TotalCost(h.problem, plan);
    const auto benchmark_start = std::chrono::steady_clock::now();
    const CentralisedSolution opt = SolveCentralised(h.problem, IpoptOptions{.tolerance = c.ipopt_tolerance});
    row.benchmark_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - benchmark_start).count();
    if (opt.ok()) {
      row.f_star = opt.f_star;
      row.relative_gap = RelativeGap(row.f_final, opt.f_star);
      row.negotiated_relative_gap = RelativeGap(summary.cost, opt.f_star);
    }
    for (int i = 0; i < n; ++i) {
      std::vector<double> committed_row;
      if (committed) committed_row.assign(plan.row(i).data(), plan.row(i).data() + h.problem.slots);
      const int session = h.session_of_station[i];
      ApplyHorizonSlot(in.sessions, c.station_specs[i], k, session, committed ? &committed_row : nullptr,
                       session >= 0 ? state.delivered_kwh[session] : 0.0, &stations[i]);
    }
    row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.push_back(row);
    if (progress) progress(row);
  }
  // Written once, when the day is done: nothing reads them during the day (pev-sim stages its
  // --out and discards it unless the day completes), and serialising 40 files every horizon
  // took a quarter of the day's time outside Ipopt (docs/day.md "The same day in process: pev-sim --day").
  SaveStationStates(state_dir, stations);
  return out;
}

}  // namespace pevsched
