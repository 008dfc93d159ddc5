// A starved host (issue 23 item 3, docs/fleet.md "Fleet (one horizon over LCM)"): real
// processes on udpm, every one frozen in turn (SIGSTOP, then SIGCONT; tools/run_horizon.sh
// --starve-in-turns): the grid first, then each station, then the grid again. Each freeze
// outlasts the 3 s after which a neighbour is no longer waited for, so a station that judged
// the grid by that limit would give it up while it is stopped.
#include <gtest/gtest.h>

#include "fleet_harness.hpp"

namespace pevsched::fleet_test {
namespace {

// Nobody calls the live grid silent, every frozen process noticed its own freeze, and the plan
// commits balanced. A station frozen while the others went on either rejoined or is cleanly
// absent (its row 0), as for a single stopped station (FleetProperty7).
TEST(StarvedHost, EveryProcessFrozenInTurnsAndNobodyCallsTheLiveGridSilent) {
  const fs::path dir = Scratch("starved");
  const int n = 4;
  const ShellRun fleet = RunHorizon(dir, 23500,
                                    " --set fleet.stations=" + std::to_string(n) +
                                        " --set 'fleet.sessions_file=\"\"'" + CommonSets(2000) +
                                        " --round-timeout-ms 500 --starve-in-turns 4 --pause-after-s 1");
  ASSERT_EQ(fleet.code, 0) << fleet.output;
  const nlohmann::json s = ReadJson(dir / "summary.json");
  ASSERT_TRUE(s["committed"].get<bool>()) << s["reason"];
  EXPECT_LE(s["balance_error_max"].get<double>(), 1e-9);
  const nlohmann::json plan = ReadJson(dir / "plan.json");
  EXPECT_LE(PlanBalanceError(plan), 1e-9);
  ExpectNobodyCalledTheGridSilent(dir, s);
  const nlohmann::json grid = ReadJson(dir / "grid.json");
  EXPECT_GE(grid["stalls"].get<int>(), 2) << "the grid, frozen twice, did not notice";
  const std::vector<int> missing = s["missing_stations"].get<std::vector<int>>();
  for (int i = 0; i < n; ++i) {
    const nlohmann::json st = ReadJson(dir / ("station_" + std::to_string(i) + ".json"));
    EXPECT_GE(st["stalls"].get<int>(), 1) << "station " << i << " did not notice its own freeze";
    const int code = s["exit_codes"]["station_" + std::to_string(i)].get<int>();
    if (std::find(missing.begin(), missing.end(), i) == missing.end()) {
      EXPECT_EQ(code, 0) << "station " << i;
    } else {
      for (const auto& v : plan["x_kw"][i]) EXPECT_EQ(v.get<double>(), 0.0) << "station " << i;
      EXPECT_TRUE(code == 0 || code == 4) << "station " << i << " exit " << code;
    }
  }
}

}  // namespace
}  // namespace pevsched::fleet_test
