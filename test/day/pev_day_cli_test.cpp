// pev-day as a user runs it, on a short day that pev-sim --day ran in process (8 stations,
// T = 16, slots 64..75, an 80 kW feeder; no LCM, seconds): the config, the --sets and the slots come from the
// day's record STATE/day.json, and whatever would score the wrong day (another config, other
// --sets, slots the day did not run, a missing or empty state directory) exits 2 naming what
// and why, and writes nothing.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/run.hpp"
#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using pevsched::testing::BinDir;
using pevsched::testing::FleetYaml;
using pevsched::testing::ReadJson;
using pevsched::testing::Scratch;
using pevsched::testing::Shell;
using pevsched::testing::ShellRun;
using pevsched::testing::SourceDir;

constexpr int kFrom = 64, kTo = 75;
const std::string kSets =
    " --set fleet.stations=8 --set fleet.slots=16 --set 'fleet.sessions_file=\"\"' --set termination.max_iterations=300"
    " --set grid.transformer_kw=80";  // congested: the three baselines differ

// The in-process day, shared by the tests: its OUT/state holds the station files and day.json.
const fs::path& Day() {
  static const fs::path dir = [] {
    const fs::path d = Scratch("sim_day");
    const ShellRun r = Shell(BinDir() + "/pev-sim --config " + FleetYaml() + " --out " + (d / "sim").string() +
                        fmt::format(" --day {}:{}", kFrom, kTo) + kSets);
    EXPECT_EQ(r.code, 0) << r.output;
    return d;
  }();
  return dir;
}

std::string State() { return (Day() / "sim" / "state").string(); }

ShellRun PevDay(const std::string& args, const fs::path& out) {
  return Shell(BinDir() + "/pev-day --no-plots --out " + out.string() + " " + args);
}

// A refusal: exit 2, every expected piece in the message, nothing written to --out.
void ExpectRefused(const std::string& args, const std::vector<std::string>& says) {
  const fs::path out = Scratch("refused") / "out";
  const ShellRun r = PevDay(args, out);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
  for (const std::string& s : says) EXPECT_NE(r.output.find(s), std::string::npos) << "'" << s << "' in\n" << r.output;
  EXPECT_FALSE(fs::exists(out)) << args;
}

// `pev-day --state DIR --out X` scores the day DIR/day.json records: its 8 stations (the --set
// of the run, not fleet.yaml's 40) and its slots, with the fleet's wall time the sum of the
// horizons' recorded wall_s, against the centralised MPC's.
TEST(PevDayCli, ReadsConfigSetsAndSlotsFromTheDayRecord) {
  const nlohmann::json record = ReadJson(fs::path(State()) / "day.json");
  ASSERT_EQ(record["from_slot"], kFrom);
  double recorded_wall = 0.0;
  for (const auto& [k, h] : record["horizons"].items()) recorded_wall += h["wall_s"].get<double>();
  ASSERT_GT(recorded_wall, 0.0) << "pev-sim --day must record each horizon's wall time";

  const fs::path out = Scratch("from_record") / "out";
  const ShellRun r = PevDay("--state " + State(), out);
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = ReadJson(out / "summary.json");
  EXPECT_EQ(s["stations"], 8);
  EXPECT_EQ(s["slots_per_horizon"], 16);
  EXPECT_EQ(s["from_slot"], kFrom);
  EXPECT_EQ(s["to_slot"], kTo);
  EXPECT_EQ(s["station_slots_missing"], 0);
  EXPECT_EQ(s["horizons"], kTo - kFrom + 1);
  EXPECT_NEAR(s["wall_s"].get<double>(), recorded_wall, 1e-9);
  const double mpc_wall = s["baselines"]["centralised_mpc"]["wall_s"].get<double>();
  EXPECT_NEAR(s["wall_ratio_vs_centralised_mpc"].get<double>(), recorded_wall / mpc_wall, 1e-9);

  // The second line: each baseline's delivered energy, fully-served share and cost, as in
  // summary.json (printed to 0.1 kWh, 0.1 % and 0.01 EUR).
  const std::regex line(
      "baselines: uncontrolled delivered ([0-9.]+) kWh, fully served ([0-9.]+) %, cost (-?[0-9.]+) EUR; "
      "centralised MPC delivered ([0-9.]+) kWh, fully served ([0-9.]+) %, cost (-?[0-9.]+) EUR; "
      "offline delivered ([0-9.]+) kWh, fully served ([0-9.]+) %, cost (-?[0-9.]+) EUR");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, line)) << r.output;
  const nlohmann::json kpis[] = {s["baselines"]["uncontrolled"], s["baselines"]["centralised_mpc"], s["offline"]};
  for (int b = 0; b < 3; ++b) {
    EXPECT_NEAR(std::stod(m[1 + 3 * b]), kpis[b]["energy_delivered_in_window_kwh"].get<double>(), 0.051) << b;
    EXPECT_NEAR(std::stod(m[2 + 3 * b]), 100 * kpis[b]["sessions_fully_served_share"].get<double>(), 0.051) << b;
    EXPECT_NEAR(std::stod(m[3 + 3 * b]), kpis[b]["day_cost_eur"].get<double>(), 0.0051) << b;
  }
}

// The same flags the day ran with are accepted; a subrange of the day too.
TEST(PevDayCli, TheDaysOwnFlagsAndASubrangeAreAccepted) {
  const fs::path out = Scratch("own_flags") / "out";
  const ShellRun r = PevDay(fmt::format("--state {} --config {} --from {} --to {} --no-baselines", State(), FleetYaml(), kFrom,
                                   kTo - 1) + kSets,
                       out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadJson(out / "summary.json")["to_slot"], kTo - 1);
}

TEST(PevDayCli, SlotsOutsideTheRecordedDayAreRefused) {
  ExpectRefused("--state " + State() + " --to 200", {"--to 200", fmt::format("{}..{}", kFrom, kTo), "day.json"});
  ExpectRefused("--state " + State() + " --from 10", {"--from 10", fmt::format("{}..{}", kFrom, kTo)});
}

TEST(PevDayCli, SetsThatDisagreeWithTheRecordAreRefused) {
  // The day's own --sets but one: fleet.stations=8 missing (the config's 40 would be scored).
  ExpectRefused("--state " + State() + " --set fleet.slots=16", {"--set", "sets", "fleet.stations=8", "day.json"});
}

TEST(PevDayCli, AnotherConfigIsRefused) {
  const fs::path other = Scratch("other_config") / "fleet.yaml";
  fs::copy_file(FleetYaml(), other);
  ExpectRefused("--state " + State() + " --config " + other.string(), {"--config " + other.string(), FleetYaml()});
}

TEST(PevDayCli, AMissingOrEmptyStateDirectoryIsRefused) {
  const std::string day = fmt::format(" --config {} --from {} --to {}", FleetYaml(), kFrom, kTo) + kSets;
  const fs::path none = Scratch("no_state") / "nope";
  ExpectRefused("--state " + none.string() + day, {"--state " + none.string(), "no such directory"});
  const fs::path empty = Scratch("empty_state");
  ExpectRefused("--state " + empty.string() + day, {"--state " + empty.string(), "no station state file"});
  // Without a day record and without --config: nothing says which day it is.
  ExpectRefused("--state " + empty.string(), {"day.json", "--config"});
}

}  // namespace
