// Bad input through the real binaries, where a user hits it (issue 11 §4): pev-station and
// pev-grid on a state directory whose file breaks the physics, pev-sim on such a state, on an
// impossible scenario row or an out-of-range config value, pev-scenario on a config too large.
// Each exits 2 with a message naming the file, the line and the key, and writes nothing: no
// output directory, no output file, the state file unchanged. The session index, the charger
// and the EV limit come from the shipped scenario and config/fleet.yaml, read naively here.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "pev_test_util.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

using testing::ShellRun;
using testing::RunTool;

constexpr int kStation = 1, kSlot = 70;  // the shipped scenario plugs an EV into station 1 at 16:30

// The index (file order) of the session the shipped scenario has at station 1 in slot 70.
int SessionAtSlot() {
  const auto rows = testing::NaiveCsvRows(testing::DataDir() / "default_sessions.csv");
  for (size_t j = 0; j < rows.size(); ++j)
    if (std::stoi(rows[j][0]) == kStation && std::stoll(rows[j][1]) <= kSlot && kSlot < std::stoll(rows[j][2]))
      return static_cast<int>(j);
  ADD_FAILURE() << "the shipped scenario has no EV at station 1 in slot 70";
  return -1;
}

// A state directory whose station_1.json has `entry` for slot 70 (`plans` for plan rows), and
// the line that holds the bad value.
fs::path BadState(const std::string& name, const std::string& committed, const std::string& plans) {
  const fs::path dir = testing::Scratch("cli_" + name) / "state";
  fs::create_directories(dir);
  testing::WriteText(dir / "station_1.json", "{\"station\": 1,\n\"committed\": {\n" + committed + "},\n\"plans\": {\n" +
                                                 plans + "}\n}\n");
  return dir;
}

void ExpectRefusedAndNothingWritten(const ShellRun& r, const fs::path& state, const std::string& where,
                                    const std::string& key, const std::string& expected, const fs::path& out) {
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find((state / "station_1.json").string() + ":" + where), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("key '" + key + "'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << out;
  EXPECT_EQ(std::distance(fs::directory_iterator(state), fs::directory_iterator()), 1) << "a file appeared in the state";
}

const std::string kFleet = "--config " + testing::FleetYaml() + " --horizon 71 --lcm-url memq:// ";

TEST(BadInputCli, StationAndGridRefuseANegativeStateEnergy) {
  const std::string entry = "\"70\": {\"session\": " + std::to_string(SessionAtSlot()) +
                            ", \"power_kw\": 4,\n \"energy_kwh\": -1e9}";
  const fs::path state = BadState("energy", entry, "");
  const std::string before = testing::ReadText(state / "station_1.json");
  const fs::path out = state.parent_path() / "out";
  for (const std::string tool : {"pev-station", "pev-grid"}) {
    const std::string station = tool == "pev-station" ? " --station 0" : "";
    const ShellRun r = RunTool(tool, kFleet + "--state " + state.string() + " --out " + out.string() + station);
    ExpectRefusedAndNothingWritten(r, state, "4:16", "committed.70.energy_kwh", "expected a finite number in [0, ", out);
    EXPECT_EQ(testing::ReadText(state / "station_1.json"), before) << tool;
  }
}

TEST(BadInputCli, StationRefusesAPowerAboveTheCharger) {
  // The charger is 11 kW (config/fleet.yaml station.p_max_kw) and this EV's AC limit 11 kW too.
  const auto rows = testing::NaiveCsvRows(testing::DataDir() / "default_sessions.csv");
  const double limit = std::min(11.0, std::stod(rows[SessionAtSlot()][5]));
  const std::string entry = "\"70\": {\"session\": " + std::to_string(SessionAtSlot()) +
                            ",\n \"power_kw\": 11893, \"energy_kwh\": 1}";
  const fs::path state = BadState("power", entry, "");
  const fs::path out = state.parent_path() / "out";
  const ShellRun r = RunTool("pev-station", kFleet + "--state " + state.string() + " --out " + out.string() + " --station 1");
  char range[64];
  std::snprintf(range, sizeof range, "in [0, %g] kW", limit);
  ExpectRefusedAndNothingWritten(r, state, "4:14", "committed.70.power_kw", range, out);
}

TEST(BadInputCli, SimRefusesAWarmStartOf1e308) {
  const fs::path state = BadState("plan", "", "\"70\": [0, 1e308]\n");
  const fs::path out = state.parent_path() / "sim";
  const ShellRun r = RunTool("pev-sim", "--config " + testing::FleetYaml() + " --state " + state.string() + " --out " +
                                      out.string() + " --no-plots --set fleet.horizon=71");
  ExpectRefusedAndNothingWritten(r, state, "5:11", "plans.70.1", "in [0, 11] kW", out);
}

TEST(BadInputCli, SimRefusesAnImpossibleScenarioRow) {
  const fs::path dir = testing::Scratch("cli_scenario");
  std::string text = testing::ReadText(testing::DataDir() / "default_sessions.csv");
  text += "39,90,95,5000,75,11,Big Ask\n";  // 5000 kWh from a 75 kWh battery
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n')) - 1;
  testing::WriteText(dir / "sessions.csv", text);
  const ShellRun r = RunTool("pev-sim", "--config " + testing::FleetYaml() + " --out " + (dir / "out").string() +
                                      " --no-plots --set fleet.sessions_file=" + (dir / "sessions.csv").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "sessions.csv").string() + ":" + std::to_string(line) + ": key 'energy_kwh'"),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("battery_kwh = 75"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(BadInputCli, SimAndScenarioRefuseConfigValuesBeyondTheLimits) {
  const fs::path dir = testing::Scratch("cli_config");
  for (const std::string set : {"dynamics.dt=1e308", "noise.std=1e308", "grid.transformer_kw=1e308", "fleet.stations=100000"}) {
    const std::string key = set.substr(0, set.find('='));
    const ShellRun sim = RunTool("pev-sim", "--config " + testing::FleetYaml() + " --out " + (dir / "out").string() +
                                          " --no-plots --set " + set);
    EXPECT_EQ(sim.code, 2) << set << ": " << sim.output;
    // The --set is named with its value (the file is not to blame).
    EXPECT_NE(sim.output.find("--set " + set + ": key '" + key + "': expected at most"), std::string::npos) << sim.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << set;
    const ShellRun scenario = RunTool("pev-scenario", "--config " + testing::FleetYaml() + " --out " +
                                                    (dir / "s.csv").string() + " --set " + set);
    EXPECT_EQ(scenario.code, 2) << set << ": " << scenario.output;
    EXPECT_NE(scenario.output.find("key '" + key + "'"), std::string::npos) << scenario.output;
    EXPECT_FALSE(fs::exists(dir / "s.csv")) << set;
  }
}

}  // namespace
}  // namespace pevsched
