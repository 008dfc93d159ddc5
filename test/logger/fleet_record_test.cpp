// pev-logger records a real fleet horizon (tools/run_horizon.sh --log full) at full rate: no
// sequence gap on PEV_GRADIENT and, channel by channel, as many messages as run_horizon's own
// recorder (a second pev-logger).
#include <gtest/gtest.h>

#include <map>

#include "logger_harness.hpp"

namespace pevsched::logger_test {
namespace {

TEST(PevLoggerFleet, RecordsAFullHorizonWithZeroLoss) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  ASSERT_TRUE(fs::exists(Tool("pev-grid"))) << "build pev-grid, pev-station, pev-benchmark";
  const ScratchDir dir("logger_fleet");
  const fs::path out = dir / "horizon";
  const std::string url = UdpmUrl(27900);
  LoggerRun run = StartLogger({"--lcm-url", url, "--fleet-agents", "41", (dir / "logger.lcmlog").string()},
                              dir / "summary.json");
  const ShellRun shell = Shell("PEV_BIN_DIR=" + BinDir() + " " + SourceDir() + "/tools/run_horizon.sh --out " +
                             out.string() + " --log full --port 27900 --set termination.max_iterations=100 "
                             "--round-timeout-ms 20000");
  const int code = shell.code;
  const std::string& output = shell.output;
  ASSERT_EQ(code, 0) << output;
  const auto reference = ChannelCounts((out / "horizon_64.lcmlog").string());
  // Every LCM instance publishes LCM_SELF_TEST once at start-up; neither logger keeps it.
  EXPECT_EQ(reference.count("LCM_SELF_TEST"), 0u);
  ASSERT_GT(reference.count("PEV_GRADIENT"), 0u) << output;
  const auto j = StopLogger(run, [&] {
    return ChannelCounts((dir / "logger.lcmlog").string()) == reference;
  });
  EXPECT_EQ(ChannelCounts((dir / "logger.lcmlog").string()), reference);
  EXPECT_EQ(j["channels"]["PEV_GRADIENT"]["messages"], reference.at("PEV_GRADIENT"));
  EXPECT_EQ(j["channels"]["PEV_GRADIENT"]["seq_gaps"], 0);
  EXPECT_EQ(j["channels"]["PEV_GRADIENT"]["duplicates"], 0);
  // Every other channel is gap-free too, PEV_BENCHMARK included (its seq once started at 1).
  for (const auto& [channel, c] : j["channels"].items()) EXPECT_EQ(c["seq_gaps"], 0) << channel << ": " << j.dump(1);
  EXPECT_EQ(j["queue_drops"], 0);
}

}  // namespace
}  // namespace pevsched::logger_test
