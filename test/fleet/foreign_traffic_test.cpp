// Property 5: foreign traffic on the fleet's bus is dropped and counted and moves no
// allocation: the plan equals a clean run's. Twice: with security.auth: off, the receive screen
// alone (another fleet, another horizon, a stale iteration, an unknown sender, undecodable
// bytes, NaN payloads); and with auth on (the default), an intruder without the key who also
// replays every sealed message it hears and forges the grid's commit: AuthBus drops it all.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "support/fleet_harness.hpp"
#include "fleet/intruder.hpp"

namespace pevsched::fleet_test {
namespace {

// Runs a dirty horizon on `port` beside the intruder (src/fleet/intruder.hpp, the one
// pev-intruder runs all day in tools/chaos_day.py); `replay` also sends back, one iteration
// later, every sealed message it heard (a recording of this run) and forges the commit.
ShellRun RunWithIntruder(const fs::path& out, int port, const std::string& sets, bool replay) {
  std::atomic<bool> done{false};
  bool opened = false;
  IntruderStats stats;
  // The default fleet: 40 stations and the grid.
  std::thread intruder([&] {
    opened = RunIntruder({"udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0", 40, replay}, done, &stats);
  });
  const ShellRun dirty = RunHorizon(out, port, sets);
  done = true;
  intruder.join();
  EXPECT_TRUE(opened);
  EXPECT_GT(stats.bursts, 0) << "the intruder heard no iteration: it tested nothing";
  return dirty;
}

TEST(FleetProperty5, ForeignTrafficIsDroppedCountedAndMovesNothing) {
  const fs::path dir = Scratch("foreign");
  const std::string sets = CommonSets(200) + " --round-timeout-ms 20000 --set security.auth=off";
  ASSERT_EQ(RunHorizon(dir / "clean", 21700, sets).code, 0);
  const ShellRun dirty = RunWithIntruder(dir / "dirty", 21800, sets, false);
  ASSERT_EQ(dirty.code, 0) << dirty.output;

  const nlohmann::json clean = ReadJson(dir / "clean" / "summary.json");
  const nlohmann::json s = ReadJson(dir / "dirty" / "summary.json");
  for (const char* reason : {"foreign_fleet", "foreign_horizon", "unknown_sender", "stale_iteration",
                             "non_finite", "undecodable"})
    EXPECT_GT(s["messages_dropped"].value(reason, 0), 0) << reason << " in " << s["messages_dropped"].dump();
  // Nothing moved: the plan is the clean run's, bit for bit.
  EXPECT_EQ(ReadJson(dir / "dirty" / "plan.json")["x_kw"], ReadJson(dir / "clean" / "plan.json")["x_kw"]);
  EXPECT_EQ(s["f_final"].get<double>(), clean["f_final"].get<double>());
  EXPECT_EQ(s["iterations"], clean["iterations"]);
  // Neither run went on at a round timeout: no edge was absent, so bit equality is the claim.
  EXPECT_EQ(clean["timed_out_rounds"].get<int64_t>(), 0);
  EXPECT_EQ(s["timed_out_rounds"].get<int64_t>(), 0);
}

// The default: authenticated. The clean run is unauthenticated, so this also shows that
// authentication changes no number.
TEST(FleetProperty5, IntruderWithoutTheKeyForgingAndReplayingMovesNothing) {
  const fs::path dir = Scratch("intruder");
  const std::string sets = CommonSets(200) + " --round-timeout-ms 20000";
  ASSERT_EQ(RunHorizon(dir / "clean", 24600, sets + " --set security.auth=off").code, 0);
  const ShellRun dirty = RunWithIntruder(dir / "dirty", 24700, sets, true);
  ASSERT_EQ(dirty.code, 0) << dirty.output;
  const nlohmann::json clean = ReadJson(dir / "clean" / "summary.json");
  const nlohmann::json s = ReadJson(dir / "dirty" / "summary.json");
  for (const char* reason : {"bad_mac", "replayed"})
    EXPECT_GT(s["messages_dropped"].value(reason, 0), 0) << reason << " in " << s["messages_dropped"].dump();
  // The screen never saw the forgeries: AuthBus dropped them first.
  for (const char* reason : {"foreign_fleet", "foreign_horizon", "non_finite", "undecodable"})
    EXPECT_EQ(s["messages_dropped"].value(reason, 0), 0) << reason << " in " << s["messages_dropped"].dump();
  EXPECT_EQ(ReadJson(dir / "dirty" / "plan.json")["x_kw"], ReadJson(dir / "clean" / "plan.json")["x_kw"]);
  EXPECT_EQ(s["f_final"].get<double>(), clean["f_final"].get<double>());
  EXPECT_EQ(s["iterations"], clean["iterations"]);
  // Neither run went on at a round timeout: no edge was absent, so bit equality is the claim.
  EXPECT_EQ(clean["timed_out_rounds"].get<int64_t>(), 0);
  EXPECT_EQ(s["timed_out_rounds"].get<int64_t>(), 0);
  // The stations applied the grid's plan, not the forged kIntruderPlanKw everywhere.
  for (int i = 0; i < 40; ++i) {
    const nlohmann::json st = ReadJson(dir / "dirty" / ("station_" + std::to_string(i) + ".json"));
    EXPECT_EQ(st["planned_kw"], ReadJson(dir / "dirty" / "plan.json")["x_kw"][i][0]) << i;
    EXPECT_NE(st["planned_kw"].get<double>(), kIntruderPlanKw) << i;
  }
}

}  // namespace
}  // namespace pevsched::fleet_test
