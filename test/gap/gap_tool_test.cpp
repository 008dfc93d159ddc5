// pev-gap on a real fleet horizon's log (tools/run_horizon.sh) against what the fleet and
// pev-sim report, and on damaged copies of that log.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/run.hpp"
#include "support/scratch.hpp"
#include "support/time_scale.hpp"

#include "pev/benchmark_t.hpp"
#include "pev/gradient_t.hpp"
#include "protocol/codec.hpp"
#include "transport/event_log.hpp"

namespace {

namespace fs = std::filesystem;

using pevsched::testing::BinDir;
using pevsched::testing::ReadJson;
using pevsched::testing::ReadText;
using pevsched::testing::Scratch;
using pevsched::testing::SourceDir;
using pevsched::testing::WriteText;

// The exit code of `cmd`; what it printed in *output when asked for.
int ShellCode(const std::string& cmd, std::string* output = nullptr) {
  const pevsched::testing::ShellRun r = pevsched::testing::Shell(cmd);
  if (output) *output = r.output;
  return r.code;
}

// One CSV line split on commas, honouring double quotes (pev-sim quotes its labels).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"') {
      if (quoted && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else {
        quoted = !quoted;
      }
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

// Rows as column name -> value.
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::map<std::string, std::string>> rows;
  if (!std::getline(in, line)) return rows;
  const std::vector<std::string> header = SplitCsv(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitCsv(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

// The columns that do not depend on the benchmark, which a cut or garbage may have removed.
std::map<std::string, std::string> Own(std::map<std::string, std::string> row) {
  for (const char* k : {"f_star", "residual", "relative_gap"}) row.erase(k);
  return row;
}

int RunGap(const fs::path& log, const fs::path& out, std::string* output = nullptr) {
  return ShellCode(BinDir() + "/pev-gap " + log.string() + " --out " + out.string() +
                   " --config " + SourceDir() + "/config/fleet.yaml",
               output);
}

// One real horizon (100 iterations) and pev-gap on its log, shared by the suite: a fleet costs
// seconds, and every test reads the same log.
class GapTool : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = Scratch("gap");
    std::string out;
    fleet_code_ = ShellCode("PEV_BIN_DIR=" + BinDir() + " " + SourceDir() + "/tools/run_horizon.sh --config " +
                            SourceDir() + "/config/fleet.yaml --out " + (dir_ / "fleet").string() +
                            " --port 26100 --timeout-s " + pevsched::testing::ScaledSeconds(240) + " --set termination.max_iterations=100"
                            " --round-timeout-ms 20000 --log full",  // the cut tests need every iteration
                        &out);
    for (const auto& e : fs::directory_iterator(dir_ / "fleet"))
      if (e.path().extension() == ".lcmlog") log_ = e.path();
    gap_code_ = RunGap(log_, dir_ / "gap", &gap_output_);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static inline fs::path dir_, log_;
  static inline int fleet_code_ = -1, gap_code_ = -1;
  static inline std::string gap_output_;
};

TEST_F(GapTool, FStarIsTheBenchmarksExactly) {
  ASSERT_EQ(fleet_code_, 0);
  ASSERT_EQ(gap_code_, 0) << gap_output_;
  const nlohmann::json fleet = ReadJson(dir_ / "fleet" / "summary.json");
  const nlohmann::json gap = ReadJson(dir_ / "gap" / "summary.json");
  ASSERT_EQ(gap["horizons"].size(), 1u);
  const nlohmann::json& h = gap["horizons"][0];
  EXPECT_EQ(h["f_star"].get<double>(), fleet["f_star"].get<double>());
  EXPECT_FALSE(gap["log_damaged"].get<bool>());
  EXPECT_TRUE(h["missing_agents"].empty());
  // Σ reported f and F(x) recomputed from the rebuilt problem agree.
  EXPECT_LE(h["f_mismatch_max"].get<double>(), 1e-9 * std::fabs(h["f_star"].get<double>()));
  EXPECT_EQ(h["termination"]["iteration"].get<int>(), fleet["termination"]["iteration"].get<int>());
  EXPECT_EQ(h["termination"]["criterion"].get<std::string>(), fleet["termination"]["criterion"].get<std::string>());
  EXPECT_NEAR(h["x_gap_inf_kw"].get<double>(), fleet["x_gap_inf_kw"].get<double>(), 1e-9);
  EXPECT_NEAR(h["epsilon_bound"].get<double>(), fleet["epsilon_bound"].get<double>(), 1e-12);
  for (const char* png : {"gap_residual.png", "gap_states.png", "gap_balance.png"})
    EXPECT_TRUE(fs::exists(dir_ / "gap" / png)) << png;
}

TEST_F(GapTool, RelativeResidualMatchesPevSim) {
  ASSERT_EQ(gap_code_, 0) << gap_output_;
  const fs::path sim = dir_ / "sim";
  ASSERT_EQ(ShellCode(BinDir() + "/pev-sim --config " + SourceDir() +
                  "/config/fleet.yaml --set termination.max_iterations=100 --no-plots --out " + sim.string()),
            0);
  std::map<int, double> gap;
  for (const auto& r : ReadCsv(dir_ / "gap" / "gap.csv")) gap[std::stoi(r.at("iteration"))] = std::stod(r.at("relative_gap"));
  const auto traj = ReadCsv(sim / "trajectory.csv");
  ASSERT_FALSE(traj.empty());
  int compared = 0;
  for (const auto& r : traj) {
    if (r.at("dynamics") != traj[0].at("dynamics") || r.at("mode") != traj[0].at("mode")) continue;
    const int k = std::stoi(r.at("iteration"));
    ASSERT_TRUE(gap.count(k)) << "iteration " << k << " not in gap.csv";
    EXPECT_NEAR(gap[k], std::stod(r.at("relative_residual")), 1e-9) << "iteration " << k;
    ++compared;
  }
  EXPECT_GE(compared, 50);
}

TEST_F(GapTool, FinalPlanBalances) {
  ASSERT_EQ(gap_code_, 0) << gap_output_;
  const nlohmann::json h = ReadJson(dir_ / "gap" / "summary.json")["horizons"][0];
  EXPECT_EQ(h["final_source"].get<std::string>(), "plan");
  EXPECT_LE(h["balance_error_final"].get<double>(), 1e-9);
}

TEST_F(GapTool, TruncatedLogYieldsRowsUpToTheCut) {
  ASSERT_EQ(gap_code_, 0) << gap_output_;
  const std::string bytes = ReadText(log_);
  const fs::path cut = dir_ / "cut.lcmlog";
  WriteText(cut, bytes.substr(0, bytes.size() / 2 + 7));  // +7: inside an event, not at a boundary
  std::string output;
  EXPECT_EQ(RunGap(cut, dir_ / "gap_cut", &output), 3) << output;
  const auto full = ReadCsv(dir_ / "gap" / "gap.csv");
  const auto rows = ReadCsv(dir_ / "gap_cut" / "gap.csv");
  ASSERT_FALSE(rows.empty());
  EXPECT_LT(rows.size(), full.size());
  // Every iteration but the last two read was heard in full and matches the intact log. (Two:
  // the recorder hears each agent's group on its own socket, so the log may hold a station's
  // gradient(k + 1) before the grid's gradient(k).)
  ASSERT_GT(rows.size(), 2u);
  for (size_t i = 0; i + 2 < rows.size(); ++i) EXPECT_EQ(Own(rows[i]), Own(full[i])) << "row " << i;
  EXPECT_TRUE(ReadJson(dir_ / "gap_cut" / "summary.json")["log_damaged"].get<bool>());
}

TEST_F(GapTool, GarbageIsSkippedWithResync) {
  ASSERT_EQ(gap_code_, 0) << gap_output_;
  std::string bytes = ReadText(log_);
  bytes.insert(bytes.size() / 2, std::string(4096, '\x5a'));
  const fs::path bad = dir_ / "garbage.lcmlog";
  WriteText(bad, bytes);
  std::string output;
  EXPECT_EQ(RunGap(bad, dir_ / "gap_bad", &output), 3) << output;
  const auto full = ReadCsv(dir_ / "gap" / "gap.csv");
  const auto rows = ReadCsv(dir_ / "gap_bad" / "gap.csv");
  ASSERT_FALSE(rows.empty());
  // Rows before the garbage and after it: the first and the last iteration are both there.
  EXPECT_EQ(rows.front().at("iteration"), full.front().at("iteration"));
  EXPECT_EQ(rows.back().at("iteration"), full.back().at("iteration"));
  EXPECT_EQ(Own(rows.front()), Own(full.front()));
  const nlohmann::json s = ReadJson(dir_ / "gap_bad" / "summary.json");
  EXPECT_TRUE(s["log_damaged"].get<bool>());
  EXPECT_GE(s["skipped_bytes"].get<int>(), 4096);
}

// A lossy run's log, made from the real one: station 5's gradient(10) and the benchmark dropped.
TEST_F(GapTool, LostGradientAndBenchmarkAreReported) {
  ASSERT_EQ(gap_code_, 0) << gap_output_;
  const fs::path lossy = dir_ / "lossy.lcmlog";
  // Drop the iteration-10 gradient of a station whose x moved from 9 to 10 (one with an EV
  // plugged in: an idle station's x stays 0, and losing it would change nothing).
  int victim = -1;
  {
    std::map<int, std::vector<double>> x9, x10;
    pevsched::LogReader reader(log_.string());
    pevsched::LogRecord r;
    while (reader.Next(&r)) {
      pev::gradient_t g;
      if (!pevsched::Decode(r.data.data(), r.data.size(), &g)) continue;
      if (g.header.iteration == 9) x9[g.header.sender_id] = g.x;
      if (g.header.iteration == 10) x10[g.header.sender_id] = g.x;
    }
    for (const auto& [sender, x] : x10)
      if (victim < 0 && sender < static_cast<int>(x10.size()) - 1 && x9.count(sender) && x9[sender] != x) victim = sender;
  }
  ASSERT_GE(victim, 0) << "no station moved between iterations 9 and 10";
  {
    pevsched::LogReader reader(log_.string());
    pevsched::LogWriter writer(lossy.string());
    pevsched::LogRecord r;
    while (reader.Next(&r)) {
      pev::gradient_t g;
      pev::benchmark_t b;
      if (pevsched::Decode(r.data.data(), r.data.size(), &b)) continue;
      if (pevsched::Decode(r.data.data(), r.data.size(), &g) && g.header.sender_id == victim &&
          g.header.iteration == 10)
        continue;
      ASSERT_TRUE(writer.Write(r.channel, r.timestamp, r.data.data(), r.data.size()));
    }
    ASSERT_TRUE(writer.Close());
  }
  std::string output;
  EXPECT_EQ(RunGap(lossy, dir_ / "gap_lossy", &output), 3) << output;
  const auto full = ReadCsv(dir_ / "gap" / "gap.csv");
  const auto rows = ReadCsv(dir_ / "gap_lossy" / "gap.csv");
  ASSERT_EQ(rows.size(), full.size());
  ASSERT_GT(rows.size(), 11u);
  EXPECT_EQ(rows[10].at("iteration"), "10");
  EXPECT_EQ(std::stoi(rows[10].at("agents_heard")), std::stoi(full[10].at("agents_heard")) - 1);
  EXPECT_EQ(rows[10].at("stale_agents"), "1");
  EXPECT_EQ(rows[10].at("f_star"), "");  // no benchmark: null, not a made-up number
  // F(10) uses the victim's x(9): it differs from the full log's, and the next iteration is exact.
  EXPECT_NE(rows[10].at("f_recomputed"), full[10].at("f_recomputed"));
  EXPECT_EQ(rows[11].at("f"), full[11].at("f"));
  EXPECT_EQ(rows[11].at("balance_error"), full[11].at("balance_error"));
  const nlohmann::json s = ReadJson(dir_ / "gap_lossy" / "summary.json");
  EXPECT_FALSE(s["log_damaged"].get<bool>());
  const nlohmann::json& h = s["horizons"][0];
  EXPECT_TRUE(h["f_star"].is_null());
  EXPECT_TRUE(h["x_gap_inf_kw"].is_null());
  EXPECT_EQ(h["missing_agents"], nlohmann::json::array({victim}));
  bool warned = false;
  for (const auto& w : h["warnings"]) warned = warned || w.get<std::string>().find("benchmark") != std::string::npos;
  EXPECT_TRUE(warned) << h["warnings"];
}

// The config's ε bound and rebuilt problems are only the log's when the fleet is the same: a
// config of 8 stations (or 16 slots) against the 40-station, 96-slot log is refused, naming
// both sizes, and writes nothing.
TEST_F(GapTool, ConfigOfAnotherFleetIsRefused) {
  ASSERT_FALSE(log_.empty());
  const nlohmann::json own = ReadJson(dir_ / "gap" / "summary.json")["horizons"][0];
  const int agents = own["agents"].get<int>(), slots = own["slots"].get<int>();
  const struct {
    std::string sets, config_says;
  } cases[] = {{" --set fleet.stations=8 --set 'fleet.sessions_file=\"\"'", fmt::format("9 agents (stations + grid) and {} slots", slots)},
               {" --set fleet.slots=16", fmt::format("{} agents (stations + grid) and 16 slots", agents)}};
  for (const auto& c : cases) {
    const fs::path out = dir_ / "gap_other_fleet";
    std::string output;
    EXPECT_EQ(ShellCode(BinDir() + "/pev-gap " + log_.string() + " --out " + out.string() + " --config " + SourceDir() +
                        "/config/fleet.yaml" + c.sets,
                    &output),
              2)
        << output;
    EXPECT_NE(output.find(c.config_says), std::string::npos) << output;
    EXPECT_NE(output.find(fmt::format("has {} agents and {} slots", agents, slots)), std::string::npos) << output;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(GapToolArgs, UnreadableLogIsExit2) {
  const fs::path out = Scratch("gap_noinput") / "out";
  EXPECT_EQ(ShellCode(BinDir() + "/pev-gap /nonexistent/x.lcmlog --out " + out.string()), 2);
  EXPECT_EQ(ShellCode(BinDir() + "/pev-gap"), 2);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
