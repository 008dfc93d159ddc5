// A fleet across hosts (issue 11 §7): tools/netns_fleet.sh puts 8 stations on 4 network
// namespaces and the grid, the benchmark and the recorder on a fifth, joined by veths to a
// bridge as on one LAN segment (ttl=1, one fleet key for all). Needs root, iproute2 and, for
// the netem test, the kernel's sch_netem: without them the script exits 2 naming what is
// missing, and the test fails with that message (it never skips).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "support/fleet_harness.hpp"

namespace pevsched::fleet_test {
namespace {

// The small fleet of the in-process tests (SmallFleet), 200 iterations.
const std::string kSmallFleet = " --set fleet.stations=8 --set 'fleet.sessions_file=\"\"'" + CommonSets(200) + " --no-plots";
// Every station host's link, both directions: delay 2 ± 1 ms, 5 % loss, 1 % duplicates, 25 % of
// the packets (50 % correlated) sent at once, ahead of delayed ones.
const std::string kNetem = "delay 2ms 1ms loss 5% duplicate 1% reorder 25% 50%";

ShellRun NetnsFleet(const fs::path& out, int port, const std::string& extra) {
  return Shell("PEV_BIN_DIR=" + BinDir() + " " + SourceDir() + "/tools/netns_fleet.sh --config " + SourceDir() +
               "/config/fleet.yaml --out " + out.string() + " --port " + std::to_string(port) +
               " --timeout-s 480 --log full " + extra);  // every iteration is read back
}

// Every station ran on a station host and the grid on the grid host: the grid heard all of
// them only across the bridge (ttl=1 stays on the segment; nothing joins the namespaces to the
// host it runs on).
void ExpectSpreadOverHosts(const fs::path& dir, const nlohmann::json& summary) {
  const nlohmann::json hosts = ReadJson(dir / "hosts.json");
  ASSERT_EQ(hosts["hosts"].size(), 5u) << hosts.dump();
  EXPECT_EQ(summary["stations"].get<int>(), 8);
  EXPECT_EQ(summary["missing_stations"].size(), 0u) << summary["missing_stations"].dump();
}

void Report(const std::string& what, const nlohmann::json& s) {
  std::cout << what << ": iterations " << s["iterations"] << ", relative gap " << s["relative_gap"]
            << " (negotiated " << s["negotiated_relative_gap"] << "), balance " << s["balance_error_max"] << ", wall " << s["wall_s"] << " s, received "
            << s["messages_received"] << ", dropped " << s["messages_dropped"].dump() << "\n";
}

// Without impairment the LAN changes nothing: the plan is the single-host run's to the bit.
TEST(FleetAcrossHosts, WithoutImpairmentThePlanEqualsTheSingleHostRunBitForBit) {
  const fs::path dir = Scratch("netns_exact");
  // Nothing is lost, so a round never waits for a timeout; a patient one keeps a slow round on
  // a loaded machine from dropping an edge.
  const std::string sets = kSmallFleet + " --round-timeout-ms 20000";
  const ShellRun one = RunHorizon(dir / "one_host", 24100, sets);
  ASSERT_EQ(one.code, 0) << one.output;
  const ShellRun lan = NetnsFleet(dir / "lan", 24200, sets);
  ASSERT_EQ(lan.code, 0) << lan.output;

  const nlohmann::json s1 = ReadJson(dir / "one_host" / "summary.json");
  const nlohmann::json s2 = ReadJson(dir / "lan" / "summary.json");
  Report("one host", s1);
  Report("five hosts", s2);
  ExpectSpreadOverHosts(dir / "lan", s2);
  ASSERT_TRUE(s1["committed"].get<bool>());
  ASSERT_TRUE(s2["committed"].get<bool>());
  EXPECT_EQ(s2["iterations"].get<int64_t>(), s1["iterations"].get<int64_t>());
  EXPECT_EQ(s2["f_final"].get<double>(), s1["f_final"].get<double>());
  EXPECT_EQ(s2["f_star"].get<double>(), s1["f_star"].get<double>());
  const nlohmann::json p1 = ReadJson(dir / "one_host" / "plan.json");
  const nlohmann::json p2 = ReadJson(dir / "lan" / "plan.json");
  ASSERT_EQ(p2["x_kw"].size(), 8u);
  for (size_t i = 0; i < p1["x_kw"].size(); ++i)
    for (size_t t = 0; t < p1["x_kw"][i].size(); ++t)
      ASSERT_EQ(p2["x_kw"][i][t].get<double>(), p1["x_kw"][i][t].get<double>()) << "station " << i << " slot " << t;
  EXPECT_EQ(p2["s_kw"], p1["s_kw"]);
  // The recorder on the grid host heard every agent's gradient of every iteration across the
  // bridge, and the negotiation moved x: the equality is not that of two idle runs.
  EXPECT_EQ(s2["iterations"].get<int64_t>(), 200);
  const auto gradients = GradientsInLog(s2["log"].get<std::string>());
  ASSERT_EQ(gradients.size(), 201u * 9u);
  double moved = 0.0;
  for (int i = 0; i < 9; ++i)
    for (size_t t = 0; t < gradients.at({0, i}).x.size(); ++t)
      moved = std::max(moved, std::fabs(gradients.at({200, i}).x[t] - gradients.at({0, i}).x[t]));
  // (5e-3 kW with the exact limits of config/fleet.yaml, whose fill start is closer to the end;
  // 0.05 and more with the soft ones. The plans are compared bit for bit.)
  EXPECT_GT(moved, 1e-3);
  // Nothing was lost on the way. The only drops allowed are `unknown_run`: a station can hear
  // another's problem before the grid's announcement that names the run (on one host too);
  // they never reach an allocation, as the equal plans show.
  for (const auto& [reason, count] : s2["messages_dropped"].items())
    EXPECT_EQ(reason, "unknown_run") << count << " dropped: " << s2["messages_dropped"].dump();
}

// The impaired runs' common checks on the run `lan` that wrote `dir`; `*summary` is its summary.
void ExpectBalancedAndNearTheBenchmark(const fs::path& dir, const ShellRun& lan, const std::string& what,
                                       nlohmann::json* summary) {
  ASSERT_EQ(lan.code, 0) << lan.output;
  const nlohmann::json s = *summary = ReadJson(dir / "summary.json");
  Report(what, s);
  ExpectSpreadOverHosts(dir, s);
  ASSERT_TRUE(s["committed"].get<bool>()) << s["reason"];
  EXPECT_LE(s["balance_error_max"].get<double>(), 1e-9);
  EXPECT_LE(PlanBalanceError(ReadJson(dir / "plan.json")), 1e-9);
  // The gap is the committed plan's F against pev-benchmark's F*, which the benchmark solved on
  // the grid host from the problems that crossed the bridge.
  const double f_star = ReadJson(dir / "benchmark.json")["f_star"].get<double>();
  EXPECT_EQ(s["f_star"].get<double>(), f_star);
  const double gap = (s["f_final"].get<double>() - f_star) / std::fabs(f_star);
  EXPECT_NEAR(s["relative_gap"].get<double>(), gap, 1e-12);
  EXPECT_LT(std::fabs(gap), 1e-2);
  // The committed plan's gap is mostly the projection onto the hard limits (1.07e-3 with and
  // without loss on this fleet); the negotiated plan's shows what the loss did (4.6e-5 without).
  EXPECT_LT(std::fabs(s["negotiated_relative_gap"].get<double>()), 1e-2);
}

// Real netem (tools/netns_fleet.sh --netem SPEC) needs the kernel's sch_netem, which this
// project's CI machines lack (CONFIG_NET_SCH_NETEM is not set), so no ctest runs it; the hub
// below applies the same SPEC in user space and runs everywhere.

// The same impairments from a hub in user space (tools/netns_hub.py) in the bridge's place, on a
// kernel with or without sch_netem: each frame crossing a station host's link is lost (5 %),
// duplicated (1 %), sent at once (25 %) or delayed 2 ± 1 ms, once per impaired link it crosses.
TEST(FleetAcrossHosts, UnderAUserSpaceNetemHubTheCommittedPlanIsBalancedAndNearTheBenchmark) {
  const fs::path dir = Scratch("netns_hub");
  nlohmann::json s;
  ASSERT_NO_FATAL_FAILURE(ExpectBalancedAndNearTheBenchmark(
      dir, NetnsFleet(dir, 24500, kSmallFleet + " --round-timeout-ms 100 --hub '" + kNetem + "'"),
      "five hosts through the user-space hub", &s));
  const nlohmann::json hub = ReadJson(dir / "hub.json");
  std::cout << "hub: " << hub.dump() << "\n";
  EXPECT_GT(hub["lost"].get<int64_t>(), 0);
  EXPECT_GT(hub["duplicated"].get<int64_t>(), 0);
  EXPECT_GT(hub["sent_at_once"].get<int64_t>(), 0);
}

// The same loss as netem's, injected by the services themselves (--loss 0.05 on every receive
// path), across the hosts: loss handling on a real LAN segment where no netem is to be had.
TEST(FleetAcrossHosts, UnderInjectedLossTheCommittedPlanIsBalancedAndNearTheBenchmark) {
  const fs::path dir = Scratch("netns_loss");
  nlohmann::json s;
  ASSERT_NO_FATAL_FAILURE(ExpectBalancedAndNearTheBenchmark(
      dir, NetnsFleet(dir, 24400, kSmallFleet + " --round-timeout-ms 100 --loss 0.05 --loss-seed 7"),
      "five hosts, 5 % injected loss", &s));
  EXPECT_GT(s["messages_dropped"]["injected_loss"].get<int64_t>(), 0);
}

}  // namespace
}  // namespace pevsched::fleet_test
