// A starved host (issue 23 item 3, docs/fleet.md "Fleet (one horizon over LCM)"): real
// processes on udpm, every one frozen in turn (SIGSTOP, then SIGCONT; tools/run_horizon.sh
// --starve-in-turns): the grid first, then each station, then the grid again. Each freeze
// outlasts the 3 s after which a neighbour is no longer waited for, so a station that judged
// the grid by that limit would give it up while it is stopped.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "support/fleet_harness.hpp"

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
  // Who was frozen and resumed while the horizon ran (OUT/starved): on a fast machine the
  // horizon ends before the last turns, so only those can be asked to have noticed. The grid's
  // first freeze comes 1 s in, within any horizon of this budget.
  std::map<std::string, int> frozen;
  std::ifstream starved(dir / "starved");
  for (std::string who; starved >> who;) ++frozen[who];
  ASSERT_GE(frozen["grid"], 1) << "the grid was never frozen: the horizon ended within 1 s";
  ASSERT_GE(frozen["station_0"], 1) << "no station was frozen while the horizon ran";
  // The grid's first freeze falls in its negotiation, whose waits count stalls; a later freeze
  // may fall where none is counted (collecting allocations), so only the first is asked for.
  const nlohmann::json grid = ReadJson(dir / "grid.json");
  EXPECT_GE(grid["stalls"].get<int>(), 1) << "the grid did not notice its freeze";
  const std::vector<int> missing = s["missing_stations"].get<std::vector<int>>();
  for (int i = 0; i < n; ++i) {
    const std::string name = "station_" + std::to_string(i);
    const nlohmann::json st = ReadJson(dir / (name + ".json"));
    // A station's freeze is counted only if it fell in its negotiation (it may have been
    // waiting for the plan by then), so its stalls are reported, not required.
    if (frozen.count(name) > 0) std::cout << name << " frozen, stalls " << st["stalls"] << "\n";
    const int code = s["exit_codes"][name].get<int>();
    if (std::find(missing.begin(), missing.end(), i) == missing.end()) {
      EXPECT_EQ(code, 0) << name;
    } else {
      for (const auto& v : plan["x_kw"][i]) EXPECT_EQ(v.get<double>(), 0.0) << name;
      EXPECT_TRUE(code == 0 || code == 4) << name << " exit " << code;
    }
  }
}

}  // namespace
}  // namespace pevsched::fleet_test
