// The launcher's lean log against a full one of the same run: a small fleet horizon
// (tools/run_horizon.sh, lean by default) recorded at the same time by a second pev-logger
// keeping everything. pev-gap must report the same final gap, balance and termination on both,
// and the lean log must hold exactly the iterations docs/logging.md "pev-logger" promises.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "logger_harness.hpp"
#include "pev/flux_t.hpp"
#include "pev/gradient_t.hpp"
#include "protocol/codec.hpp"

namespace pevsched::logger_test {
namespace {

// The launcher's default (tools/run_horizon.sh): every 20th iteration and the last 3.
constexpr int kEvery = 20, kTail = 3;
const std::string kFleetSets = " --set fleet.stations=8 --set 'fleet.sessions_file=\"\"'";
const std::string kSmallFleet = kFleetSets + " --set termination.max_iterations=207 --no-plots";  // 207: the end is no multiple of 20

// Iterations of the gradients in a log, and how many events are not per-iteration traffic.
struct Shape {
  std::set<int> gradient_iterations;
  std::map<std::string, int64_t> other_channels;
};

Shape ShapeOf(const std::string& path) {
  Shape s;
  LogReader r(path);
  LogRecord rec;
  while (r.Next(&rec)) {
    pev::gradient_t g;
    pev::flux_t f;
    if (Decode(rec.data.data(), rec.data.size(), &g)) s.gradient_iterations.insert(g.header.iteration);
    else if (!Decode(rec.data.data(), rec.data.size(), &f)) ++s.other_channels[rec.channel];
  }
  EXPECT_FALSE(r.damaged()) << path;
  return s;
}

nlohmann::json GapOf(const fs::path& log, const fs::path& out) {
  const ShellRun shell = Shell(Tool("pev-gap") + " " + log.string() + " --no-plots --out " + out.string() +
                             " --config " + SourceDir() + "/config/fleet.yaml" + kFleetSets);
  const int code = shell.code;
  const std::string& output = shell.output;
  EXPECT_EQ(code, 0) << output;
  std::ifstream in(out / "summary.json");
  EXPECT_TRUE(in.good()) << output;
  return in.good() ? nlohmann::json::parse(in) : nlohmann::json();
}

TEST(LeanLog, PevGapGivesTheFullLogsFinalFigures) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  ASSERT_TRUE(fs::exists(Tool("pev-gap"))) << "build pev-gap, pev-grid, pev-station, pev-benchmark";
  const ScratchDir dir("logger_lean");
  const fs::path out = dir / "horizon";
  const std::string url = UdpmUrl(27100);
  const std::string full = (dir / "full.lcmlog").string();
  LoggerRun run = StartLogger({"-l", url, "--fleet-agents", "9", full}, dir / "summary.json");
  const ShellRun shell = Shell("PEV_BIN_DIR=" + BinDir() + " " + SourceDir() + "/tools/run_horizon.sh --out " +
                             out.string() + " --port 27100 --round-timeout-ms 20000" + kSmallFleet);
  const int code = shell.code;
  const std::string& output = shell.output;
  ASSERT_EQ(code, 0) << output;
  std::string lean;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().extension() == ".lcmlog") lean = e.path().string();
  ASSERT_FALSE(lean.empty()) << output;
  const auto lean_counts = ChannelCounts(lean);
  // The full recorder has heard the run once it holds at least what the lean one kept.
  StopLogger(run, [&] {
    const auto f = ChannelCounts(full);
    for (const auto& [channel, n] : lean_counts)
      if (!f.count(channel) || f.at(channel) < n) return false;
    return true;
  });

  const Shape full_shape = ShapeOf(full), lean_shape = ShapeOf(lean);
  ASSERT_GT(full_shape.gradient_iterations.size(), static_cast<size_t>(2 * kEvery)) << "too short a run to thin";
  const int last = *full_shape.gradient_iterations.rbegin();
  std::set<int> want;
  for (int k : full_shape.gradient_iterations)
    if (k % kEvery == 0 || k > last - kTail) want.insert(k);
  EXPECT_EQ(lean_shape.gradient_iterations, want);
  EXPECT_EQ(lean_shape.other_channels, full_shape.other_channels);  // announcements, problems, benchmark, plan
  EXPECT_LT(fs::file_size(lean) * 4, fs::file_size(full));

  const nlohmann::json gf = GapOf(full, dir / "gap_full"), gl = GapOf(lean, dir / "gap_lean");
  ASSERT_EQ(gf["horizons"].size(), 1u);
  ASSERT_EQ(gl["horizons"].size(), 1u);
  const nlohmann::json& hf = gf["horizons"][0];
  const nlohmann::json& hl = gl["horizons"][0];
  EXPECT_TRUE(hf["complete"].get<bool>()) << hf.dump(1);
  EXPECT_EQ(hf["final_source"], "plan");
  for (const char* key : {"termination", "f_final", "f_star", "relative_gap_final", "balance_error_final",
                          "x_gap_inf_kw", "epsilon_bound", "final_source", "projection_kw",
                          "projection_total_kw", "missing_agents", "complete", "agents", "slots"})
    EXPECT_EQ(hl[key], hf[key]) << key;
  // And as the fleet itself reported them.
  std::ifstream in(out / "summary.json");
  const auto fleet = nlohmann::json::parse(in);
  EXPECT_EQ(hl["termination"]["iteration"], fleet["termination"]["iteration"]);
  EXPECT_EQ(hl["termination"]["criterion"], fleet["termination"]["criterion"]);
}

}  // namespace
}  // namespace pevsched::logger_test
