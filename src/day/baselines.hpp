#pragma once
// What the fleet's day is compared with, each applied through the same charger physics
// (ApplyDay) and scored by the same KPIs:
//   - uncontrolled: every EV charges as fast as it can from arrival until full, blind to P;
//   - centralised MPC: the same receding horizons the fleet solves (charging/horizon/fleet_builder.hpp,
//     the same information), each solved by Ipopt instead of negotiated and committed through
//     the same projection onto the hard limits;
//   - offline: the whole day solved once by Ipopt with perfect foresight (day/day_problem.hpp).
#include <cstdint>
#include <string>

#include "centralised/ipopt_solver.hpp"
#include "day/day_problem.hpp"
#include "day/day_schedule.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {

DaySchedule RunUncontrolled(const FleetInputs& in, int64_t k0, int64_t k1);

struct CentralisedMpcRun {
  DaySchedule schedule;
  int horizons = 0;
  int horizons_failed = 0;  // Ipopt did not solve: the plan in force (an earlier horizon's) applied
  double ipopt_solve_s = 0.0;
  double wall_s = 0.0;      // the whole run: building every horizon, solving, applying
};

CentralisedMpcRun RunCentralisedMpc(const FleetInputs& in, int64_t k0, int64_t k1, const IpoptOptions& options);

struct OfflineRun {
  CentralisedSolution solution;  // of DayProblem: f_star is offline_optimal_cost_eur
  DaySchedule schedule;          // x* applied through the charger physics
};

OfflineRun RunOffline(const FleetInputs& in, const DayProblem& day, const IpoptOptions& options);

}  // namespace pevsched
