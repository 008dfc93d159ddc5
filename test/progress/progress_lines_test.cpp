// A main job that talks: with stdout a pipe (not a terminal), tools/run_day.sh and pev-sim --day
// print one line per finished horizon and pev-sim one line per finished run, each as it
// happens, not at the end. "As it happens" is checked by what does not exist yet when the line is read: the day's
// summary.json (pev-day runs after every horizon), pev-sim's summary.json (written after every
// run).
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/run.hpp"
#include "support/scratch.hpp"
#include "support/time_scale.hpp"

namespace {

namespace fs = std::filesystem;

using pevsched::testing::BinDir;
using pevsched::testing::ReadJson;
using pevsched::testing::ScratchDir;
using pevsched::testing::SourceDir;

struct Line {
  std::string text;
  bool file_existed;  // the watched file, when the line was read
};

// Runs `cmd` with stdout a pipe, reading it line by line as it comes.
int ReadLines(const std::string& cmd, const fs::path& watched, std::vector<Line>* lines) {
  return pevsched::testing::ShellLines(cmd, [&](const std::string& line) { lines->push_back({line, fs::exists(watched)}); });
}

TEST(ProgressLines, RunDayPrintsEachHorizonAsItFinishes) {
  const ScratchDir dir("progress");
  const fs::path out = dir / "day";
  constexpr int kFrom = 64, kTo = 66;
  std::vector<Line> lines;
  const int code = ReadLines(
      "PEV_BIN_DIR=" + BinDir() + " " + SourceDir() + "/tools/run_day.sh --config " + SourceDir() +
          "/config/fleet.yaml --from " + std::to_string(kFrom) + " --to " + std::to_string(kTo) + " --out " +
          out.string() + " --port 27200 --round-timeout-ms 20000 --timeout-s " + pevsched::testing::ScaledSeconds(120) +
          " --no-plots --no-baselines --set fleet.stations=8 --set 'fleet.sessions_file=\"\"'"
          " --set termination.max_iterations=100 2>" + (dir / "stderr.txt").string(),
      out / "summary.json", &lines);
  ASSERT_EQ(code, 0);
  const std::regex progress(R"(^run_day: horizon (\d+): committed (yes|no), (\d+) iterations, gap (\S+), ([0-9.]+) s, run_horizon exit (\d+)\n$)");
  int next = kFrom;
  for (const Line& l : lines) {
    std::smatch m;
    if (!std::regex_match(l.text, m, progress)) continue;
    ASSERT_EQ(std::stoi(m[1]), next) << l.text;  // one line per horizon, in order
    EXPECT_FALSE(l.file_existed) << "read only after the day had ended: " << l.text;
    // The figures are the horizon's own, from its summary.json.
    const nlohmann::json s = ReadJson(out / "horizons" / std::to_string(next) / "summary.json");
    EXPECT_EQ(m[2] == "yes", s["committed"].get<bool>()) << l.text;
    EXPECT_EQ(std::stoi(m[3]), s["iterations"].get<int>()) << l.text;
    EXPECT_NEAR(std::stod(m[4]), s["relative_gap"].get<double>(), 0.006 * std::fabs(s["relative_gap"].get<double>()));
    EXPECT_NEAR(std::stod(m[5]), s["wall_s"].get<double>(), 0.051);
    EXPECT_EQ(m[6], "0");
    ++next;
  }
  EXPECT_EQ(next, kTo + 1) << "horizons with a progress line: " << next - kFrom;
}

TEST(ProgressLines, PevSimPrintsEachRunAsItFinishes) {
  const ScratchDir dir("progress");
  const fs::path out = dir / "sim";
  std::vector<Line> lines;
  // The embedded default (the paper's Fig. 1) cut to two runs, each long enough (about a second)
  // that a line printed after the first run is read well before the second has finished.
  const int code = ReadLines(BinDir() + "/pev-sim --no-plots --out " + out.string() +
                                 " --set termination.max_iterations=200000 --set output.record_every=2000"
                                 " --set 'runs=[{dynamics: sign, mode: node, dt: 0.1}, {dynamics: linear, mode: node, dt: 0.2}]'",
                             out / "summary.json", &lines);
  ASSERT_EQ(code, 0);
  const nlohmann::json summary = ReadJson(out / "summary.json");
  ASSERT_TRUE(summary.contains("runs")) << summary.dump(1).substr(0, 400);
  const auto& runs = summary["runs"];
  ASSERT_EQ(runs.size(), 2u);
  size_t seen = 0;
  for (const Line& l : lines) {
    if (seen < runs.size() && l.text.rfind(runs[seen]["label"].get<std::string>() + " ", 0) == 0) {
      EXPECT_NE(l.text.find("rel.residual="), std::string::npos) << l.text;
      // Every run's line but the last comes while later runs are still to go.
      if (seen + 1 < runs.size()) {
        EXPECT_FALSE(l.file_existed) << l.text;
      }
      ++seen;
    }
  }
  EXPECT_EQ(seen, runs.size());
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front().text.rfind("F* = ", 0), 0u) << lines.front().text;
}

// pev-sim --day on a pipe: one line per horizon as it finishes (before the day's summary.json
// exists), then a pev-day command that, run as printed, scores the day: the 8 stations and
// T = 16 of the --set's given reach it (its day.csv has exactly 8 station columns).
TEST(ProgressLines, SimDayPrintsEachHorizonAndAScoreCommandThatRuns) {
  const ScratchDir dir("progress");
  const fs::path out = dir / "sim day";  // a space: the printed command must quote it
  constexpr int kFrom = 64, kTo = 67;
  std::vector<Line> lines;
  const int code = ReadLines(BinDir() + "/pev-sim --config " + SourceDir() + "/config/fleet.yaml --day " +
                                 std::to_string(kFrom) + ":" + std::to_string(kTo) + " --out '" + out.string() +
                                 "' --set fleet.stations=8 --set fleet.slots=16 --set 'fleet.sessions_file=\"\"'"
                                 " --set termination.max_iterations=100",
                             out / "summary.json", &lines);
  ASSERT_EQ(code, 0);
  const nlohmann::json summary = ReadJson(out / "summary.json");
  ASSERT_EQ(summary["horizons"].size(), static_cast<size_t>(kTo - kFrom + 1));
  const std::regex progress(R"(^pev-sim: horizon (\d+) \((\d+) of (\d+)\): (\d+) iterations, .*\n$)");
  int next = kFrom;
  std::string score;
  for (const Line& l : lines) {
    std::smatch m;
    if (l.text.rfind("score it: ", 0) == 0) score = l.text.substr(10, l.text.size() - 11);
    if (!std::regex_match(l.text, m, progress)) continue;
    ASSERT_EQ(std::stoi(m[1]), next) << l.text;  // one line per horizon, in order
    EXPECT_FALSE(l.file_existed) << "read only after the day had ended: " << l.text;
    EXPECT_EQ(std::stoi(m[3]), kTo - kFrom + 1) << l.text;
    EXPECT_EQ(std::stoi(m[4]), summary["horizons"][next - kFrom]["iterations"].get<int>()) << l.text;
    ++next;
  }
  EXPECT_EQ(next, kTo + 1) << "horizons with a progress line: " << next - kFrom;
  ASSERT_FALSE(score.empty()) << "no 'score it:' line";
  const pevsched::testing::ShellRun scored = pevsched::testing::Shell(score);
  ASSERT_EQ(scored.code, 0) << score << "\n" << scored.output;
  std::ifstream csv(out / "score" / "day.csv");
  std::string header;
  ASSERT_TRUE(std::getline(csv, header)) << "the printed command wrote no day.csv: " << score;
  int station_columns = 0, rows = 0;
  for (size_t at = header.find("station_"); at != std::string::npos; at = header.find("station_", at + 1))
    ++station_columns;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(station_columns, 8) << header;
  EXPECT_EQ(rows, kTo - kFrom + 1) << "slots of the scored day";
}

}  // namespace
