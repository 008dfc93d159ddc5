// Station state files: the plans kept for the warm start and the fallback, and the round trip.
#include "charging/state/station_state.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "config/config_error.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace fs = std::filesystem;
namespace {

// Station 3's EV (session 2) is plugged in over slots 7..9 and asks for 20 kWh; the other
// stations' sessions are elsewhere. Four stations with the default charger (11 kW, eta 0.95).
const std::vector<Session> kSessions = {{0, 0, 4, 5.0, 40.0, 11.0, "a"}, {1, 2, 6, 5.0, 40.0, 7.4, "b"},
                                        {3, 7, 10, 20.0, 60.0, 11.0, "c"}};
const std::vector<StationSpec> kSpecs(4);

TEST(StationState, KeepsTheNewestPlanBeforeKWhileKIsRerun) {
  StationState s;
  s.CommitPlan(10, {1, 2, 3});
  s.CommitPlan(11, {4, 5, 6});
  s.CommitPlan(12, {7, 8, 9});
  EXPECT_EQ(s.plans.size(), 2u);  // 11 and 12: older plans can no longer matter
  EXPECT_EQ(s.PlanBefore(12).horizon, 11);
  EXPECT_EQ(s.PlanBefore(12).PowerAt(12), 5.0);
  EXPECT_EQ(s.PlanBefore(13).horizon, 12);
  EXPECT_EQ(s.PlanBefore(11).horizon, -1);  // forgotten
  // Rerunning 12 (after a crash mid-horizon) still starts from 11's plan.
  s.CommitPlan(12, {7, 8, 9});
  EXPECT_EQ(s.PlanBefore(12).horizon, 11);
  EXPECT_EQ(s.PlanBefore(12).PowerAt(14), 0.0);  // beyond the plan
}

TEST(StationState, RoundTripsThroughItsFile) {
  const fs::path dir = testing::Scratch("station_state");
  StationState s;
  s.station = 3;
  s.committed[7] = {2, 3.5, 0.83125, "plan"};
  s.committed[8] = {2, 1.25, 0.296875, "fallback"};
  s.CommitPlan(7, {3.5, 1.25, 0.1});
  SaveStationState(dir.string(), s);
  const StationState r = LoadStationState(dir.string(), 3, kSessions, kSpecs[3]);
  ASSERT_EQ(r.committed.size(), 2u);
  EXPECT_EQ(r.committed.at(8).source, "fallback");
  EXPECT_EQ(r.committed.at(7).power_kw, 3.5);
  EXPECT_EQ(r.plans, s.plans);
  // The fleet state before k counts the slots before k only, and takes the plan before k.
  const FleetState before9 = LoadFleetState(dir.string(), kSessions, kSpecs, 9),
                   before8 = LoadFleetState(dir.string(), kSessions, kSpecs, 8);
  EXPECT_NEAR(before9.delivered_kwh[2], 0.83125 + 0.296875, 1e-15);
  EXPECT_EQ(before8.delivered_kwh[2], 0.83125);
  EXPECT_EQ(before8.delivered_kwh[0], 0.0);
  ASSERT_EQ(before8.plan_before.size(), 4u);
  EXPECT_EQ(before8.plan_before[3].horizon, 7);
  EXPECT_EQ(before8.plan_before[0].horizon, -1);  // stations without a file have no plan
}

TEST(StationState, ACorruptFileIsBadInputNamingIt) {
  const fs::path dir = testing::Scratch("station_state_bad");
  std::ofstream(dir / "station_1.json") << R"({"station": 1, "committed": {"x7": {"session": 0, "power_kw": 1, "energy_kwh": 1}}})";
  try {
    LoadStationState(dir.string(), 1, kSessions, kSpecs[1]);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("station_1.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pevsched
