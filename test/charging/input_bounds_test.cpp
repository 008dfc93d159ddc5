// The validators of issue 11 §4, in process: state files, scenario rows and config values out of
// their physical or documented range are ConfigErrors naming the file, the line (and column for
// JSON), the key and what was expected. Expected lines and columns are found in the text the
// test wrote, and the bounds come from the sessions and specs the test built, never from the
// code under test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "config/config_error.hpp"
#include "config/json_file.hpp"
#include "config/sim_config.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/scenario/session_file.hpp"
#include "charging/state/station_state.hpp"
#include "pev_test_util.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

// "line:column" of the first occurrence of `needle` in `text`, 1-based.
std::string WhereIs(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  const size_t line_start = text.rfind('\n', at);
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  const size_t column = at - (line_start == std::string::npos ? 0 : line_start + 1) + 1;
  return std::to_string(line) + ":" + std::to_string(column);
}

// Station 1's EV (session 1: 7.4 kW AC limit, 12 kWh asked of a 40 kWh battery) is plugged in
// over slots 5..8. Chargers: 11 kW, eta 0.95 (StationSpec's defaults, written out here).
const std::vector<Session> kSessions = {{0, 0, 4, 5.0, 40.0, 11.0, "a"}, {1, 5, 9, 12.0, 40.0, 7.4, "b"}};
std::vector<StationSpec> Specs() {
  std::vector<StationSpec> specs(2);
  for (auto& s : specs) s.p_max_kw = 11.0, s.eta = 0.95;
  return specs;
}

// Writes station_1.json with `committed` and `plans` entries as given, and expects loading it to
// fail at `needle` (the offending value's text) naming `key` and saying `expected`.
void ExpectStateRefused(const std::string& name, const std::string& committed, const std::string& plans,
                        const std::string& needle, const std::string& key, const std::string& expected) {
  const fs::path dir = testing::Scratch("bounds_" + name);
  const std::string text = "{\n \"station\": 1,\n \"committed\": {\n" + committed + "\n },\n \"plans\": {" + plans + "}\n}\n";
  testing::WriteText(dir / "station_1.json", text);
  try {
    LoadStationState(dir.string(), 1, kSessions, Specs()[1]);
    ADD_FAILURE() << name << ": expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "station_1.json").string() + ":" + WhereIs(text, needle) + ": key '" + key + "'"),
              std::string::npos) << name << ": " << what;
    EXPECT_NE(what.find(expected), std::string::npos) << name << ": " << what;
  }
  // The fleet state is built through the same loader.
  EXPECT_THROW(LoadFleetState(dir.string(), kSessions, Specs(), 9), ConfigError) << name;
}

TEST(StateBounds, AValidFileLoads) {
  const fs::path dir = testing::Scratch("bounds_ok");
  // 7.4 kW for a slot stores at most 0.95 * 0.25 * 7.4 = 1.7575 kWh.
  testing::WriteText(dir / "station_1.json", R"({"station": 1, "committed": {"5": {"session": 1, "power_kw": 7.4,
    "energy_kwh": 1.75, "source": "plan"}, "4": {"session": -1, "power_kw": 0, "energy_kwh": 0}},
    "plans": {"5": [7.4, 11, 0]}})");
  const StationState s = LoadStationState(dir.string(), 1, kSessions, Specs()[1]);
  EXPECT_EQ(s.committed.at(5).power_kw, 7.4);
  EXPECT_EQ(s.plans.at(5).size(), 3u);
}

TEST(StateBounds, NegativeEnergyIsRefused) {
  ExpectStateRefused("neg_energy", R"(  "5": {"session": 1, "power_kw": 4, "energy_kwh": -1e9})", "", "-1e9",
                     "committed.5.energy_kwh", "expected a finite number in [0, ");
}

TEST(StateBounds, MoreEnergyThanThePowerStoresIsRefused) {
  // 4 kW over a 15-min slot at eta 0.95 stores 0.95 kWh, not 2.
  ExpectStateRefused("stored", R"(  "5": {"session": 1, "power_kw": 4, "energy_kwh": 2})", "", "2}",
                     "committed.5.energy_kwh", "expected at most eta * slot hours * power_kw = ");
}

TEST(StateBounds, PowerAboveTheEvLimitIsRefused) {
  // min(charger 11, EV 7.4) = 7.4 kW.
  ExpectStateRefused("power", R"(  "6": {"session": 1, "power_kw": 11893, "energy_kwh": 1})", "", "11893",
                     "committed.6.power_kw", "in [0, 7.4] kW");
}

TEST(StateBounds, PowerWhileUnpluggedIsRefused) {
  ExpectStateRefused("unplugged", R"(  "2": {"session": -1, "power_kw": 3, "energy_kwh": 0})", "", "3,",
                     "committed.2.power_kw", "in [0, 0] kW");
}

TEST(StateBounds, ASessionTheScenarioDoesNotPlugInThereIsRefused) {
  ExpectStateRefused("session", R"(  "6": {"session": 0, "power_kw": 1, "energy_kwh": 0.2})", "", "0,",
                     "committed.6.session", "expected 1, the session the scenario has plugged in");
}

TEST(StateBounds, ASlotAfterTheEvLeftIsRefused) {
  // Session 1 departs at slot 9 (exclusive): in slot 9 nothing is plugged in at station 1.
  ExpectStateRefused("departed", R"(  "9": {"session": 1, "power_kw": 1, "energy_kwh": 0.2})", "", "1, \"power_kw\"",
                     "committed.9.session", "expected -1");
}

TEST(StateBounds, PlanRowsOutsideTheChargerAreRefused) {
  ExpectStateRefused("plan_huge", "", R"("5": [1, 1e308, 2])", "1e308", "plans.5.1", "in [0, 11] kW (station.p_max_kw)");
  ExpectStateRefused("plan_neg", "", R"("5": [-0.5])", "-0.5", "plans.5.0", "in [0, 11] kW");
  ExpectStateRefused("plan_empty", "", R"("5": [])", "[]", "plans.5", "expected a list of 1 to 672 powers");
}

TEST(StateBounds, SlotKeysOutOfRangeAreRefused) {
  ExpectStateRefused("slot_neg", R"(  "-5": {"session": -1, "power_kw": 0, "energy_kwh": 0})", "", "{\"session\"",
                     "committed.-5", "expected a slot key, an integer in [0, 351360]");
  ExpectStateRefused("slot_text", "", R"("x7": [1])", "[1]", "plans.x7", "expected a slot key");
}

TEST(StateBounds, TypesAndUnknownKeysAreRefused) {
  ExpectStateRefused("string", R"(  "5": {"session": 1, "power_kw": "4", "energy_kwh": 0})", "", "\"4\"",
                     "committed.5.power_kw", "expected a finite number");
  ExpectStateRefused("unknown", R"(  "5": {"session": 1, "power_kw": 0, "energy_kwh": 0, "bonus_kwh": 3})", "", "3}",
                     "committed.5.bonus_kwh", "unknown key");
}

TEST(StateBounds, TheDeliveredEnergyCannotExceedTheRequest) {
  // With a 2 kWh request, a second slot of 1.75 kWh is more than the session asked for.
  std::vector<Session> sessions = kSessions;
  sessions[1].energy_kwh = 2.0;
  const fs::path dir = testing::Scratch("bounds_request");
  const std::string text = R"({"station": 1, "committed": {
"5": {"session": 1, "power_kw": 7.4, "energy_kwh": 1.75},
"6": {"session": 1, "power_kw": 7.4, "energy_kwh": 1.75}}})";
  testing::WriteText(dir / "station_1.json", text);
  try {
    LoadStationState(dir.string(), 1, sessions, Specs()[1]);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();  // slot 6 is on line 3
    EXPECT_NE(std::string(e.what()).find("committed.6.energy_kwh"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at most the 2 kWh it asked for (battery 40 kWh)"), std::string::npos) << e.what();
  }
}

TEST(JsonPosition, FindsNestedKeysArrayEntriesAndTheEnclosingValueOfAMissingKey) {
  const std::string text = "{\n  \"a\": {\"b\": [10, 20,\n   30]},\n  \"c\": \"x\"\n}";
  EXPECT_EQ(JsonPosition(text, {"a", "b", "2"}), std::make_pair(3, 4));
  EXPECT_EQ(JsonPosition(text, {"a", "b", "1"}), std::make_pair(2, 19));
  EXPECT_EQ(JsonPosition(text, {"c"}), std::make_pair(4, 8));
  EXPECT_EQ(JsonPosition(text, {"a", "z"}), std::make_pair(2, 8));  // the object that lacks it
  EXPECT_EQ(JsonPosition(text, {}), std::make_pair(1, 1));
}

// Scenario rows: physically impossible sessions are refused at their line and column name.
void ExpectScenarioRefused(const std::string& row, const std::string& column, const std::string& expected) {
  const std::string text = "# a comment\nstation,arrival_slot,departure_slot,energy_kwh,battery_kwh,max_power_kw,ev_model\n"
                           "0,60,61,2.612,64.8,11,Kia Niro\n" + row + "\n";
  try {
    ParseSessionsCsv(text, "bad.csv", 40);
    ADD_FAILURE() << row << ": expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:4: key '" + column + "'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(ScenarioBounds, ImpossibleSessionsAreRefused) {
  ExpectScenarioRefused("1,70,80,5000,75,11,X", "energy_kwh", "expected an energy in [0, battery_kwh = 75] kWh, got 5000");
  ExpectScenarioRefused("1,70,80,1e308,75,11,X", "energy_kwh", "battery_kwh = 75");
  ExpectScenarioRefused("1,-100000,80,5,75,11,X", "arrival_slot", "expected a slot in [0, 351360)");
  ExpectScenarioRefused("1,70,400000,5,75,11,X", "departure_slot", "<= 351360");
  ExpectScenarioRefused("1,70,80,5,1e6,11,X", "battery_kwh", "in (0, 1000] kWh");
  ExpectScenarioRefused("1,70,80,5,75,1e5,X", "max_power_kw", "in (0, 1000] kW");
  ExpectScenarioRefused("1,70,80,nan,75,11,X", "energy_kwh", "expected a finite number");
}

// Config values: out of their documented range, named by file, line and key.
void ExpectConfigRefused(const std::string& from, const std::string& to, const std::string& key,
                         const std::string& expected) {
  const fs::path dir = testing::Scratch("bounds_config");
  std::string text = testing::ReadText(testing::FleetYaml());
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  testing::WriteText(dir / "fleet.yaml", text);
  const std::string line = WhereIs(text, to).substr(0, WhereIs(text, to).find(':'));
  try {
    LoadFleetConfig((dir / "fleet.yaml").string(), {});
    ADD_FAILURE() << key << ": expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("fleet.yaml:" + line + ": key '" + key + "'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(ConfigBounds, ValuesBeyondTheDocumentedLimitsAreRefused) {
  ExpectConfigRefused("dt: 0.003", "dt: 1.0e308", "dynamics.dt", "expected at most 1000");
  ExpectConfigRefused("std: 0.01", "std: 1.0e308", "noise.std", "expected at most 1000");
  ExpectConfigRefused("transformer_kw: 150", "transformer_kw: 1.0e308", "grid.transformer_kw", "expected at most 100000 kW");
  ExpectConfigRefused("stations: 40", "stations: 100000", "fleet.stations", "expected at most 1000 stations");
  ExpectConfigRefused("stations: 40", "stations: 4294967304", "fleet.stations", "expected at most 1000");  // 2^32 + 8
  ExpectConfigRefused("slots: 96", "slots: 100000", "fleet.slots", "expected at most 672 slots");
  ExpectConfigRefused("p_max_kw: 11", "p_max_kw: 1.0e9", "station.p_max_kw", "expected at most 1000 kW");
  // pev-sim's paper instance: n and T have their limits too.
  const std::string sim = "problem:\n  agents: 100000000\nruns:\n  - {dynamics: sign}\n";
  try {
    ReadSimConfig(ConfigNode::Parse(sim, "sim.yaml", {}));
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.yaml:2: key 'problem.agents': expected at most 100000 agents"),
              std::string::npos) << e.what();
  }
  // On the command line the error names the --set, with its value, and the key.
  try {
    LoadFleetConfig(testing::FleetYaml(), {"dynamics.dt=1e308"});
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "--set dynamics.dt=1e308");
    EXPECT_EQ(e.key(), "dynamics.dt");
  }
}

}  // namespace
}  // namespace pevsched
