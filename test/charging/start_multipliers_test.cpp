// Start multipliers (AllocationInstance::multipliers0) on the default fleet's horizon 64: all 0
// is the default start, a given start changes the run and reaches the fleet's per-agent
// dynamics unchanged, and a start that does not fit the problem is refused.
#include <gtest/gtest.h>

#include <string>

#include "charging/config/fleet_config.hpp"
#include "charging/horizon/fleet_builder.hpp"
#include "core/dynamics/agent_dynamics.hpp"
#include "core/dynamics/allocation_solver.hpp"
#include "core/problem/energy_multipliers.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

FleetHorizon Horizon64() {
  static const FleetInputs in = LoadFleetInputs(LoadFleetConfig(testing::FleetYaml(), {}));
  FleetHorizon h = BuildFleetHorizon(in.config, in.data, in.sessions, {}, 64);
  h.termination.max_iterations = 100;
  return h;
}

TEST(StartMultipliers, AllZeroIsTheDefaultAndAGivenStartChangesTheRunAndReachesEveryAgent) {
  const FleetHorizon h = Horizon64();
  const AllocationSummary plain = AllocationSolver(h).Solve(h.x0);
  ASSERT_EQ(plain.multipliers.size(), static_cast<size_t>(h.problem.agents()));

  FleetHorizon zero = h;
  zero.multipliers0 = ZeroEnergyMultipliers(h.problem);
  EXPECT_EQ(AllocationSolver(zero).Solve(zero.x0).x, plain.x) << "an explicit all-0 start is the default";

  FleetHorizon carried = h;
  carried.multipliers0 = plain.multipliers;  // where the first run ended: a fitting start
  const AllocationSolver solver(carried);
  std::string error;
  ASSERT_TRUE(solver.IsValid(&error)) << error;
  EXPECT_NE(solver.Solve(carried.x0).x, plain.x) << "the start multipliers were ignored";
  for (int i = 0; i < carried.problem.agents(); ++i)
    EXPECT_EQ(AgentDynamics(carried, i).multipliers(), carried.multipliers0[i]) << "agent " << i;
}

TEST(StartMultipliers, AStartThatDoesNotFitTheProblemIsRefused) {
  const FleetHorizon h = Horizon64();
  const EnergyMultipliers fits = ZeroEnergyMultipliers(h.problem);
  int station = -1;  // one with a target
  for (int i = 0; i < h.stations && station < 0; ++i)
    if (!std::get<PevStationCost>(h.problem.costs[i]).targets.empty()) station = i;
  ASSERT_GE(station, 0);
  const double v = std::get<PevStationCost>(h.problem.costs[station]).targets[0].value_per_kwh;
  std::string error;
  FleetHorizon bad = h;
  bad.multipliers0 = fits;
  bad.multipliers0.pop_back();
  EXPECT_FALSE(AllocationSolver(bad).IsValid(&error));
  bad.multipliers0 = fits;
  bad.multipliers0[station].push_back(0.0);
  EXPECT_FALSE(AllocationSolver(bad).IsValid(&error));
  EXPECT_NE(error.find("agent " + std::to_string(station)), std::string::npos) << error;
  bad.multipliers0 = fits;
  bad.multipliers0[station][0] = 1.5 * v;
  EXPECT_FALSE(AllocationSolver(bad).IsValid(&error));
  bad.multipliers0[station][0] = -v;  // the edge of [-v, v] fits
  EXPECT_TRUE(AllocationSolver(bad).IsValid(&error)) << error;
}

}  // namespace
}  // namespace pevsched
