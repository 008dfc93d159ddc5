// fleet.idle_stop on the shipped default fleet: a horizon in which no station takes part runs
// one iteration, and that one iteration's plan is the one the whole budget reaches.
#include <gtest/gtest.h>

#include "charging/config/fleet_config.hpp"
#include "charging/horizon/fleet_builder.hpp"
#include "core/dynamics/allocation_solver.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

const FleetInputs& Inputs() {
  static const FleetInputs inputs = LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), {}));
  return inputs;
}

bool AnyStationActive(const FleetHorizon& h) {
  for (int i = 0; i < h.stations; ++i)
    for (int t = 0; t < h.problem.slots; ++t)
      if (h.problem.IsActive(i, t)) return true;
  return false;
}

TEST(IdleStop, OnlyHorizonsWithoutAStationRunOneIterationAndLoseNothing) {
  const FleetInputs& in = Inputs();
  FleetConfig full = in.config;
  full.idle_stop = false;
  int idle = 0, solved = 0;
  for (int64_t k = 0; k < 96; ++k) {
    const FleetHorizon h = BuildFleetHorizon(in.config, in.data, in.sessions, {}, k);
    const FleetHorizon without = BuildFleetHorizon(full, in.data, in.sessions, {}, k);
    if (AnyStationActive(h)) {
      EXPECT_EQ(h.termination.max_iterations, without.termination.max_iterations) << "k " << k;
      continue;
    }
    ++idle;
    EXPECT_EQ(h.termination.max_iterations, 1) << "k " << k;
    ASSERT_GT(without.termination.max_iterations, 1);
    if (solved++ >= 3) continue;  // the whole budget on the first few: the same plan
    const AllocationSummary one = AllocationSolver(h).Solve(h.x0);
    const AllocationSummary all = AllocationSolver(without).Solve(without.x0);
    EXPECT_EQ(one.iterations, 1);
    EXPECT_EQ(all.iterations, without.termination.max_iterations);
    EXPECT_EQ(one.x, all.x) << "k " << k;
    EXPECT_EQ(one.x.topRows(h.stations).cwiseAbs().maxCoeff(), 0.0) << "k " << k;
    for (int t = 0; t < h.problem.slots; ++t) EXPECT_EQ(one.x(h.stations, t), h.problem.b[t]) << "k " << k;
  }
  EXPECT_GT(idle, 0) << "the default weekday has idle horizons (night)";
  EXPECT_LT(idle, 96);
}

}  // namespace
}  // namespace pevsched
