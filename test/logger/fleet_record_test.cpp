// pev-logger records a real fleet horizon (tools/run_horizon.sh) at full rate: no sequence gap
// on PEV_GRADIENT and, channel by channel, as many messages as run_horizon's own pev-record.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <sys/wait.h>

#include "logger_harness.hpp"

namespace pevsched::logger_test {
namespace {

std::map<std::string, int64_t> ChannelCounts(const std::string& path) {
  std::map<std::string, int64_t> n;
  LogReader r(path);
  EXPECT_TRUE(r.good()) << r.error();
  LogRecord rec;
  while (r.Next(&rec)) ++n[rec.channel];
  EXPECT_FALSE(r.damaged()) << path << ": " << r.error();
  return n;
}

int Shell(const std::string& cmd, std::string* output) {
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) output->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PevLoggerFleet, RecordsAFullHorizonWithZeroLoss) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  ASSERT_TRUE(fs::exists(Bin() + "/pev-grid")) << "build pev-grid, pev-station, pev-benchmark";
  const ScratchDir dir("logger_fleet");
  const fs::path out = dir / "horizon";
  const std::string url = UdpmUrl(27900);
  // Every LCM instance publishes LCM_SELF_TEST once at start-up, and the logger, started first,
  // also hears pev-record's: compare the fleet's channels only.
  LoggerRun run = StartLogger({"--lcm-url", url, "--fleet-agents", "41", "--exclude", "LCM_SELF_TEST", "--out",
                               (dir / "logger.lcmlog").string()},
                        dir / "summary.json");
  std::string output;
  const int code = Shell("PEV_BIN_DIR=" + Bin() + " " + SourceDir() + "/tools/run_horizon.sh --out " +
                             out.string() + " --port 27900 --set termination.max_iterations=100 "
                             "--round-timeout-ms 20000",
                         &output);
  ASSERT_EQ(code, 0) << output;
  auto reference = ChannelCounts((out / "horizon_64.lcmlog").string());
  reference.erase("LCM_SELF_TEST");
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
