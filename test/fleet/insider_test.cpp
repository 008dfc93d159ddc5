// Issue 23's insider over real udpm (docs/security.md "What an insider can do"), on a
// 10-station fleet: an intruder holding one station's key file tries to announce a horizon,
// commit a plan, speak as another station and replay traffic (src/fleet/intruder.hpp); every
// attempt is dropped and counted, and the plan is the clean run's bit for bit. A revoked
// station is refused. A station lying on its own edges (pev-station --test-lie) moves the
// plan, but the cap and every charger's box hold.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iostream>
#include <thread>

#include "fleet/intruder.hpp"
#include "support/fleet_harness.hpp"
#include "transport/fleet_key.hpp"

namespace pevsched::fleet_test {
namespace {

constexpr int kStations = 10;
// A 90 kW feeder: the houses leave less than the plugged-in EVs ask, so the plan is interior and
// a lie has something to move (on the 150 kW default every EV charges at its limit, the commit
// projection restores that plan exactly, and a lying station could move nothing).
const std::string kFleet = " --set fleet.stations=10 --set 'fleet.sessions_file=\"\"' --set grid.transformer_kw=90" +
                           CommonSets(200) + " --no-plots";

// The clean run every dirty one is compared with, in its own state directory (its keys too).
class FleetInsider : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(Scratch("insider"));
    const ShellRun clean = RunHorizon(*dir_ / "clean", 24800, kFleet + " --state " + (*dir_ / "clean_state").string());
    ASSERT_EQ(clean.code, 0) << clean.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static nlohmann::json Clean(const std::string& file) { return ReadJson(*dir_ / "clean" / file); }
  static fs::path* dir_;
};
fs::path* FleetInsider::dir_ = nullptr;

TEST_F(FleetInsider, StationsKeysCannotAnnounceCommitSpeakAsAnotherOrReplay) {
  const fs::path out = *dir_ / "stolen", state = *dir_ / "stolen_state";
  fs::create_directories(state);
  ASSERT_EQ(WriteFleetKeyDir((state / "keys").string(), kStations, 1).status, KeyFileStatus::kOk);
  const KeyFileResult stolen = ReadPartyKeys(PartyKeyFile((state / "keys").string(), 3, kStations));
  ASSERT_EQ(stolen.status, KeyFileStatus::kOk) << stolen.error;
  std::atomic<bool> done{false};
  bool opened = false;
  IntruderStats stats;
  IntruderOptions o{"udpm://239.255.76.67:24900?ttl=0", kStations, true};
  o.stolen = stolen.keys;
  std::thread intruder([&] { opened = RunIntruder(o, done, &stats); });
  const ShellRun dirty = RunHorizon(out, 24900, kFleet + " --state " + state.string());
  done = true;
  intruder.join();
  ASSERT_TRUE(opened);
  ASSERT_EQ(dirty.code, 0) << dirty.output;
  EXPECT_GT(stats.insider_forged, 0) << "the insider heard no iteration: it tested nothing";
  EXPECT_GT(stats.replayed_this_run, 0);
  const nlohmann::json s = ReadJson(out / "summary.json");
  // Signed as the grid with its own key, tagged as another: bad MACs; a commit as itself:
  // unauthorised; this run's recordings: replayed.
  for (const char* reason : {"bad_mac", "unauthorised_sender", "replayed"})
    EXPECT_GT(s["messages_dropped"].value(reason, 0), 0) << reason << " in " << s["messages_dropped"].dump();
  for (int i = 0; i < kStations; ++i) {
    const nlohmann::json st = ReadJson(out / ("station_" + std::to_string(i) + ".json"));
    EXPECT_GT(st["messages_dropped"].value("bad_mac", 0), 0) << "station " << i << ": " << st["messages_dropped"].dump();
    EXPECT_EQ(st["planned_kw"], ReadJson(out / "plan.json")["x_kw"][i][0]) << i;
    EXPECT_NE(st["planned_kw"].get<double>(), kIntruderPlanKw) << i;
  }
  EXPECT_EQ(ReadJson(out / "plan.json")["x_kw"], Clean("plan.json")["x_kw"]);
  EXPECT_EQ(s["iterations"], Clean("summary.json")["iterations"]);
  EXPECT_EQ(s["timed_out_rounds"].get<int64_t>(), 0) << "no forgery held up a genuine message";
}

// The grid's file revokes station 4: the grid signs the list into its announcement; station 4
// falls silent and the horizon goes on without it; what station 4's files still seal (an
// intruder holding them, speaking as 4) is refused by name, at the grid and the stations.
TEST_F(FleetInsider, ARevokedStationIsRefusedAndTheHorizonCommitsWithoutIt) {
  const fs::path out = *dir_ / "revoked", state = *dir_ / "revoked_state";
  const std::string keys = (state / "keys").string();
  fs::create_directories(state);
  ASSERT_EQ(WriteFleetKeyDir(keys, kStations, 1).status, KeyFileStatus::kOk);
  ASSERT_EQ(RevokeStation(PartyKeyFile(keys, kStations, kStations), 4).status, KeyFileStatus::kOk);
  std::atomic<bool> done{false};
  IntruderStats stats;
  IntruderOptions o{"udpm://239.255.76.67:24950?ttl=0", kStations, false};
  o.stolen = ReadPartyKeys(PartyKeyFile(keys, 4, kStations)).keys;
  o.speak_as_itself = true;
  std::thread intruder([&] { RunIntruder(o, done, &stats); });
  const ShellRun r = RunHorizon(out, 24950, kFleet + " --state " + state.string());
  done = true;
  intruder.join();
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_GT(stats.insider_forged, 0);
  const nlohmann::json s = ReadJson(out / "summary.json");
  EXPECT_GT(s["messages_dropped"].value("revoked", 0), 0) << s["messages_dropped"].dump();
  EXPECT_GT(ReadJson(out / "grid.json")["messages_dropped"].value("revoked", 0), 0);
  EXPECT_TRUE(s["committed"].get<bool>());
  EXPECT_NE(s["exit_codes"]["station_4"].get<int>(), 0);
  for (int i = 0; i < kStations; ++i) {
    if (i != 4) {
      EXPECT_EQ(s["exit_codes"]["station_" + std::to_string(i)].get<int>(), 0) << i;
    }
  }
  const nlohmann::json plan = ReadJson(out / "plan.json");
  for (const auto& v : plan["x_kw"][4]) EXPECT_EQ(v.get<double>(), 0.0);
  ExpectWithinHardLimits(plan);
  std::cout << "revoked: exit codes " << s["exit_codes"].dump() << ", dropped " << s["messages_dropped"].dump() << "\n";
}

// The busiest station of the clean run (the largest planned energy: one with something to lie
// about) tells its neighbours z and fluxes scaled by 1.5, computing honestly underneath. The
// plan still commits within the hard limits; how far it moved the others is printed (and
// recorded in docs/security.md).
TEST_F(FleetInsider, AStationLyingOnItsOwnEdgesMovesThePlanButNotPastTheLimits) {
  const fs::path out = *dir_ / "lying";
  int liar = 0;
  double most = -1.0;
  const nlohmann::json clean_plan = Clean("plan.json");
  for (int i = 0; i < kStations; ++i) {
    double energy = 0.0;
    for (const auto& v : clean_plan["x_kw"][i]) energy += v.get<double>();
    if (energy > most) most = energy, liar = i;
  }
  const ShellRun r = RunHorizon(out, 24850, kFleet + " --state " + (*dir_ / "lying_state").string() +
                                                " --test-lie " + std::to_string(liar) + ":1.5");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = ReadJson(out / "summary.json");
  ASSERT_TRUE(s["committed"].get<bool>()) << s.dump();
  const nlohmann::json plan = ReadJson(out / "plan.json"), clean = Clean("plan.json");
  ExpectWithinHardLimits(plan);
  double moved_max = 0.0, moved_l1 = 0.0, clean_l1 = 0.0;
  for (int i = 0; i < kStations; ++i) {
    if (i == liar) continue;
    const nlohmann::json st = ReadJson(out / ("station_" + std::to_string(i) + ".json"));
    EXPECT_GE(st["planned_kw"].get<double>(), 0.0) << i;
    EXPECT_LE(st["planned_kw"].get<double>(), 11.0) << i;
    for (size_t t = 0; t < plan["x_kw"][i].size(); ++t) {
      const double d = std::fabs(plan["x_kw"][i][t].get<double>() - clean["x_kw"][i][t].get<double>());
      moved_max = std::max(moved_max, d);
      moved_l1 += d;
      clean_l1 += std::fabs(clean["x_kw"][i][t].get<double>());
    }
  }
  EXPECT_GT(moved_l1, 0.0) << "the lie moved nothing: it tested nothing";
  std::cout << "lying station " << liar << " (x1.5): the other stations' allocations moved by at most " << moved_max
            << " kW in a slot, " << moved_l1 / std::max(clean_l1, 1e-12) << " of their clean L1 total; relative gap "
            << s["relative_gap"] << " against " << Clean("summary.json")["relative_gap"] << " clean\n";
  RecordProperty("moved_max_kw", std::to_string(moved_max));
}

}  // namespace
}  // namespace pevsched::fleet_test
