// Peers (docs/day.md "Peers"): acnportal's UncontrolledCharging, run by tools/peers/acn_peer.py in
// tools/setup.sh's venv on the setup pev-day --peer-inputs writes, draws exactly what pev-day's
// own uncontrolled baseline draws in every station-slot (two independent implementations of
// "as fast as charger, EV and battery allow"); a peer's file is read strictly and applied
// through the charger physics; pev-day refuses a bad peer file with exit 2 and writes nothing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <tuple>
#include <utility>

#include <gtest/gtest.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/config_error.hpp"
#include "day/baselines.hpp"
#include "day/peer_schedule.hpp"
#include "io/output_dir.hpp"
#include "charging/data/csv_reader.hpp"
#include "charging/pev_test_util.hpp"
#include "charging/state/charging.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;
using testing::FleetYaml;
using testing::SourceDir;

constexpr int64_t kFrom = 0, kTo = 95;  // the default weekday

// The default weekday on 8 stations, its sessions drawn in process from the shipped seeds.
FleetInputs SmallDay() {
  return LoadFleetInputs(LoadFleetConfig(FleetYaml(), {"fleet.stations=8", "fleet.sessions_file=\"\""}));
}

// acn_peer.py's schedule for `algorithm` on `in`'s day, as planned kW per slot and station.
std::vector<std::vector<double>> AcnSchedule(const FleetInputs& in, int64_t k0, int64_t k1, const std::string& algorithm,
                                             const fs::path& dir) {
  WriteFileAtomic(dir / "inputs.json", PeerInputsJson(in, BuildDayProblem(in, k0, k1)).dump() + "\n");
  const fs::path python = fs::path(SourceDir()) / ".venv" / "bin" / "python";
  const testing::ShellRun r = testing::Shell(fmt::format("'{}' '{}' --inputs '{}' --algorithm {} --out '{}'", python.string(),
                                            (fs::path(SourceDir()) / "tools" / "peers" / "acn_peer.py").string(),
                                            (dir / "inputs.json").string(), algorithm, (dir / "acn.csv").string()));
  EXPECT_EQ(r.code, 0) << r.output << "\n(run tools/setup.sh for the venv)";
  return ReadPeerCsv((dir / "acn.csv").string(), in.config.stations, k0, k1);
}

// The whole day, and an evening window that starts with EVs already plugged in (they arrive at
// k0 with their whole request, in both).
TEST(AcnPeer, UncontrolledChargingEqualsPevDaysUncontrolledBaselineInEveryStationSlot) {
  const FleetInputs in = SmallDay();
  for (const auto& [k0, k1] : {std::pair<int64_t, int64_t>{kFrom, kTo}, {76, 83}}) {
    const fs::path dir = testing::Scratch("acn_uncontrolled");
    const std::vector<std::vector<double>> acn = AcnSchedule(in, k0, k1, "uncontrolled", dir);
    const DaySchedule ours = RunUncontrolled(in, k0, k1);
    double drawn = 0.0;
    for (int t = 0; t < ours.slots; ++t)
      for (int i = 0; i < ours.stations; ++i) {
        EXPECT_NEAR(acn[t][i], ours.power_kw(i, t), 1e-9) << "station " << i << " slot " << k0 + t;
        drawn += ours.power_kw(i, t);
      }
    EXPECT_GT(drawn, 4 * 11.0) << "a window in which nothing charges would prove nothing";
    int plugged_before = 0;
    for (const Session& s : in.sessions) plugged_before += s.arrival_slot < k0 && s.departure_slot > k0 ? 1 : 0;
    if (k0 > kFrom) {
      EXPECT_GT(plugged_before, 0) << "the evening window should start with EVs plugged in";
    }
    fs::remove_all(dir);
  }
}

TEST(PeerSchedule, AppliedThroughTheChargerPhysics) {
  // A peer asking 1000 kW of every station in every slot gets what the chargers, the EVs and
  // their batteries allow, which is the uncontrolled baseline's draw; nothing where nothing is
  // plugged in.
  const FleetInputs in = SmallDay();
  const fs::path dir = testing::Scratch("peer_physics");
  std::string csv = "slot";
  for (int i = 0; i < in.config.stations; ++i) csv += fmt::format(",station_{}_kw", i);
  for (int64_t k = kTo; k >= kFrom; --k) {  // any row order
    csv += fmt::format("\n{}", k);
    for (int i = 0; i < in.config.stations; ++i) csv += ",1000";
  }
  testing::WriteText(dir / "greedy.csv", csv + "\n");
  const PeerSchedule peer = LoadPeerSchedule("greedy=" + (dir / "greedy.csv").string(), in, kFrom, kTo);
  const DaySchedule unc = RunUncontrolled(in, kFrom, kTo);
  EXPECT_EQ(peer.name, "greedy");
  for (int t = 0; t < unc.slots; ++t)
    for (int i = 0; i < unc.stations; ++i) {
      EXPECT_DOUBLE_EQ(peer.schedule.power_kw(i, t), unc.power_kw(i, t)) << "station " << i << " slot " << t;
      if (SessionPluggedAt(in.sessions, i, kFrom + t) < 0) {
        EXPECT_EQ(peer.schedule.power_kw(i, t), 0.0);
      }
    }
  fs::remove_all(dir);
}

// The ConfigError of reading `text` as a peer file of 2 stations over slots 4..6.
ConfigError BadPeerFile(const std::string& text) {
  const fs::path dir = testing::Scratch("peer_bad");
  testing::WriteText(dir / "p.csv", text);
  try {
    ReadPeerCsv((dir / "p.csv").string(), 2, 4, 6);
  } catch (const ConfigError& e) {
    fs::remove_all(dir);
    return e;
  }
  fs::remove_all(dir);
  ADD_FAILURE() << "accepted:\n" << text;
  return ConfigError("", -1, "", "");
}

TEST(PeerSchedule, RefusesABadFileNamingLineAndColumn) {
  const std::string head = "slot,station_0_kw,station_1_kw\n";
  struct Case {
    std::string text;
    int line;
    std::string key;
  } cases[] = {
      {"slot,station_0_kw\n4,1\n5,1\n6,1\n", 1, ""},                   // one station short
      {head + "4,1,1\n5,1,-0.5\n6,1,1\n", 3, "station_1_kw"},         // negative
      {head + "4,1,1\n5,x,1\n6,1,1\n", 3, "station_0_kw"},            // not a number
      {head + "4,1,1\n5,1,inf\n6,1,1\n", 3, "station_1_kw"},          // not finite
      {head + "4,1,1\n7,1,1\n6,1,1\n", 3, "slot"},                    // outside 4..6
      {head + "4,1,1\n6,1,1\n4,2,2\n", 4, "slot"},                    // twice
      {head + "4,1,1\n6,1,1\n", 0, "slot"},                           // 5 missing
      {head + "4,1,1\n5,1\n6,1,1\n", 3, ""},                          // a field short
  };
  for (const Case& c : cases) {
    const ConfigError e = BadPeerFile(c.text);
    EXPECT_EQ(e.line(), c.line) << c.text << e.what();
    EXPECT_EQ(e.key(), c.key) << c.text << e.what();
  }
}

// pev-day scores only a real day's state: the small day run in process by pev-sim --day with
// the same --sets, so its day.json agrees with the pev-day command lines below.
fs::path SimDayState(const fs::path& dir, int64_t k0, int64_t k1) {
  const testing::ShellRun sim = testing::RunTool(
      "pev-sim", fmt::format("--config '{}' --set fleet.stations=8 --set 'fleet.sessions_file=\"\"' --day {}:{} --out '{}'",
                             FleetYaml(), k0, k1, (dir / "sim").string()));
  EXPECT_EQ(sim.code, 0) << sim.output;
  return dir / "sim" / "state";
}

TEST(PeerSchedule, PevDayRefusesABadPeerWithExit2AndWritesNothing) {
  const fs::path dir = testing::Scratch("peer_cli");
  const fs::path state = SimDayState(dir, 0, 3);
  testing::WriteText(dir / "bad.csv", "slot,station_0_kw\n0,1\n");
  const std::string day = fmt::format("--config '{}' --set fleet.stations=8 --set 'fleet.sessions_file=\"\"' --from 0 "
                                      "--to 3 --state '{}' --out '{}' --no-plots",
                                      FleetYaml(), state.string(), (dir / "out").string());
  const testing::ShellRun bad = testing::RunTool("pev-day", day + " --peer 'edf=" + (dir / "bad.csv").string() + "'");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.csv:1: expected the header"), std::string::npos) << bad.output;
  const testing::ShellRun name = testing::RunTool("pev-day", day + " --peer 'e-d-f=" + (dir / "bad.csv").string() + "'");
  EXPECT_EQ(name.code, 2) << name.output;
  EXPECT_NE(name.output.find("--peer"), std::string::npos) << name.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

// pev-day --peer with pev-day's own uncontrolled draws as the peer: the peer's KPIs, its day.csv
// column and its sessions.csv column are the uncontrolled baseline's, key for key.
TEST(PeerSchedule, PevDayReportsAPeerAsItReportsTheSameScheduleAsABaseline) {
  constexpr int64_t k0 = 68, k1 = 71;  // the evening arrivals, a short window
  const FleetInputs in = SmallDay();
  const DaySchedule unc = RunUncontrolled(in, k0, k1);
  const fs::path dir = testing::Scratch("peer_report");
  const fs::path state = SimDayState(dir, k0, k1);
  std::string csv = "slot";
  for (int i = 0; i < unc.stations; ++i) csv += fmt::format(",station_{}_kw", i);
  for (int t = 0; t < unc.slots; ++t) {
    csv += fmt::format("\n{}", k0 + t);
    for (int i = 0; i < unc.stations; ++i) csv += fmt::format(",{}", unc.power_kw(i, t));
  }
  testing::WriteText(dir / "unc.csv", csv + "\n");
  const testing::ShellRun r = testing::RunTool(
      "pev-day", fmt::format("--config '{}' --set fleet.stations=8 --set 'fleet.sessions_file=\"\"' --from {} --to {} "
                             "--state '{}' --out '{}' --no-plots --peer 'unc={}'",
                             FleetYaml(), k0, k1, state.string(), (dir / "out").string(),
                             (dir / "unc.csv").string()));
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(testing::ReadText(dir / "out" / "summary.json"));
  const nlohmann::json& base = summary.at("baselines").at("uncontrolled");
  const nlohmann::json& peer = summary.at("peers").at("unc");
  EXPECT_EQ(peer.size(), base.size());
  for (const auto& [key, value] : base.items()) EXPECT_EQ(peer.at(key), value) << key;
  EXPECT_GT(base.at("energy_drawn_kwh").get<double>(), 0.0);
  for (const auto& [file, ours, theirs] : {std::tuple{"day.csv", "uncontrolled_kw", "peer_unc_kw"},
                                           std::tuple{"sessions.csv", "uncontrolled_delivered_kwh",
                                                      "peer_unc_delivered_kwh"}}) {
    const CsvFile out = CsvFile::Read((dir / "out" / file).string());
    const auto col = [&](const std::string& name) {
      const auto at = std::find(out.header().begin(), out.header().end(), name);
      EXPECT_NE(at, out.header().end()) << file << " has no column " << name;
      return static_cast<size_t>(at - out.header().begin());
    };
    const size_t a = col(ours), b = col(theirs);
    ASSERT_EQ(b + 1, out.header().size()) << "a peer's column is the last";
    ASSERT_FALSE(out.rows().empty());
    for (const CsvFile::Row& row : out.rows()) EXPECT_EQ(row.fields[a], row.fields[b]) << file << " line " << row.line;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pevsched
