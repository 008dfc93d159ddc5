#pragma once
// A day of receding horizons in one process (pev-sim --day): for every slot k of [k0, k1] the
// same horizon the fleet builds from the same state files (charging/horizon/fleet_builder.hpp), run by the
// simulator's solver (which the fleet reproduces bit for bit), projected onto the hard limits
// as pev-grid commits it (core/problem/hard_limits.hpp), and applied by every station through
// the same ApplyHorizonSlot pev-station calls. The state files it leaves are the fleet's format,
// so pev-day scores the result exactly as it scores tools/run_day.sh's. No LCM, no processes:
// a day takes seconds, which is what lets the scenarios be compared at all.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "charging/config/fleet_config.hpp"

namespace pevsched {

struct SimDayHorizon {
  int64_t horizon = 0;
  bool warm_started = false;
  int64_t iterations = 0;
  std::string criterion;
  double f_final = 0.0;          // of the committed (projected) plan
  double f_star = 0.0;           // Ipopt's optimum of the same horizon
  double relative_gap = 0.0;     // (f_final - f_star) / |f_star|
  double negotiated_relative_gap = 0.0;  // before the projection
  double projection_kw = 0.0;
  double balance_error_rel = 0.0;
  bool committed = false;  // the plan balanced (<= 1e-9): applied as the fleet commits it
  double wall_s = 0.0;
  double benchmark_s = 0.0;  // of wall_s, Ipopt's f_star (the fleet solves that elsewhere)
};

// Runs horizons k0..k1 from the station state files in `state_dir` (created if missing; a
// state directory that already holds horizons continues from them, as the fleet would), and
// writes them back once, after the last horizon: a day that throws leaves `state_dir` as it
// was. Calls `progress` after every horizon. Throws ConfigError on corrupt state files and
// std::runtime_error when a horizon cannot be built.
std::vector<SimDayHorizon> RunSimulatedDay(const FleetInputs& in, int64_t k0, int64_t k1, const std::string& state_dir,
                                           const std::function<void(const SimDayHorizon&)>& progress = {});

}  // namespace pevsched
