// pev-sim as a user runs it: config errors exit 2 naming file, line and key; a good run writes
// every documented file, and problem.json is complete enough to re-solve without this code's
// problem builder.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "centralised/kkt_bisection.hpp"
#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/run.hpp"
#include "support/scratch.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

using testing::FleetYaml;
using testing::ReadText;
using testing::Scratch;
using testing::ShellRun;

ShellRun RunPevSim(const std::string& args) { return testing::RunTool("pev-sim", args); }

constexpr const char* kGood = R"(seed: 3
problem:
  agents: 8
  b: 400
  g: {min: 0.2, max: 0.6}
  c: {min: 0, max: 5}
network:
  topology: ring
noise:
  kind: gaussian
  std: 0.01
termination:
  max_iterations: 300
runs:
  - {dynamics: sign, mode: node, dt: 0.02}
  - {dynamics: accel-sign, mode: edge, dt: 0.02}
)";

fs::path WriteConfig(const fs::path& dir, const std::string& text) {
  const fs::path p = dir / "config.yaml";
  std::ofstream(p) << text;
  return p;
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

void ExpectConfigError(const std::string& name, const std::string& text, int line,
                       const std::string& key) {
  const fs::path dir = Scratch(name);
  const fs::path cfg = WriteConfig(dir, text);
  const ShellRun r = RunPevSim("--config " + cfg.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(cfg.string() + ":" + std::to_string(line)), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'" + key + "'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing may be written on a config error";
}

TEST(PevSimConfigErrors, WrongTypeNamesFileLineAndKey) {
  ExpectConfigError("type", Replace(kGood, "agents: 8", "agents: eight"), 3, "problem.agents");
}

TEST(PevSimConfigErrors, MissingKeyNamesFileLineAndKey) {
  // A run without the mandatory list: the error points at the top-level mapping.
  ExpectConfigError("missing", Replace(kGood, "runs:", "not_runs:"), 1, "runs");
  const fs::path dir = Scratch("missing2");
  const std::string text = Replace(kGood, "  g: {min: 0.2, max: 0.6}", "  g: {min: 0.2}");
  const fs::path cfg = WriteConfig(dir, text);
  const ShellRun r = RunPevSim("--config " + cfg.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(cfg.string() + ":5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'problem.g.max'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("missing"), std::string::npos) << r.output;
}

TEST(PevSimConfigErrors, UnknownKeyNamesFileLineAndKey) {
  ExpectConfigError("unknown", Replace(kGood, "  topology: ring", "  topology: ring\n  topolgy: star"),
                    9, "network.topolgy");
}

TEST(PevSimConfigErrors, ImpossibleRandomRegularDegreeNamesTheDegreeKey) {
  const std::string regular = "  topology: random_regular\n  degree: ";
  // 8 agents: a degree must be below 8; 7 agents: the degree must be even.
  ExpectConfigError("degree_big", Replace(kGood, "  topology: ring", regular + "8"), 9, "network.degree");
  ExpectConfigError("degree_odd", Replace(Replace(kGood, "agents: 8", "agents: 7"), "  topology: ring", regular + "3"),
                    9, "network.degree");
}

TEST(PevSimOutputs, RandomRegularRunsWithDegreeTimesNodesOverTwoEdges) {
  const fs::path dir = Scratch("regular");
  const fs::path cfg = WriteConfig(dir, Replace(kGood, "  topology: ring", "  topology: random_regular\n  degree: 3"));
  const ShellRun r = RunPevSim("--config " + cfg.string() + " --out " + (dir / "out").string() + " --no-plots");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(dir / "out" / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(in).at("edges").get<int>(), 8 * 3 / 2);
}

TEST(PevSimConfigErrors, BadOverrideAndBadFlag) {
  const fs::path dir = Scratch("override");
  const fs::path cfg = WriteConfig(dir, kGood);
  ShellRun r = RunPevSim("--config " + cfg.string() + " --out " + (dir / "out").string() +
                       " --set problem.agents=many");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--set"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'problem.agents'"), std::string::npos) << r.output;
  r = RunPevSim("--config " + cfg.string() + " --bogus");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(PevSimOutputs, WritesEveryFileAndAProblemAnIndependentSolverCanResolve) {
  const fs::path dir = Scratch("good");
  const fs::path cfg = WriteConfig(dir, kGood);
  const fs::path out = dir / "out";
  const ShellRun r = RunPevSim("--config " + cfg.string() + " --out " + out.string() + " --no-plots");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"summary.json", "trajectory.csv", "problem.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  const auto summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  ASSERT_EQ(summary["runs"].size(), 2u);
  for (const auto& run : summary["runs"]) {
    for (const char* key : {"dynamics", "mode", "iterations", "final_residual", "max_feasibility_error",
                            "epsilon_bound", "termination", "time_to_residual", "params"})
      EXPECT_TRUE(run.contains(key)) << key;
    EXPECT_TRUE(run["termination"].contains("criterion"));
  }
  // The edge run is exactly balanced under noise; the node run is allowed to drift.
  EXPECT_LE(summary["runs"][1]["max_feasibility_error"].get<double>(), 1e-9);

  std::ifstream csv(out / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("dynamics,mode,iteration,time,residual,feasibility_error,spread", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 2 * 301);

  // Rebuild the instance from problem.json alone and re-solve it by KKT bisection.
  const auto pj = nlohmann::json::parse(std::ifstream(out / "problem.json"));
  Problem p;
  p.slots = pj["T"];
  const int n = pj["n"];
  p.a.resize(n);
  p.b = Eigen::Map<const Eigen::VectorXd>(pj["b"].get<std::vector<double>>().data(), p.slots);
  for (int i = 0; i < n; ++i) {
    const auto& a = pj["agents"][i];
    QuadraticBoxCost c{a["g"], a["c"], a["x_min"], a["x_max"],
                       {a["penalty"]["kind"] == "hinge" ? PenaltyKind::kHinge : PenaltyKind::kSquaredHinge,
                        a["penalty"]["weight"]}};
    p.a[i] = a["a"];
    p.costs.emplace_back(c);
  }
  const KktBisectionSolution kkt = SolveKktBisection(p);
  ASSERT_TRUE(kkt.ok()) << kkt.BriefReport();
  const double f_star = pj["f_star"];
  EXPECT_NEAR(kkt.f, f_star, 1e-8 * std::fabs(f_star));
  EXPECT_NEAR(summary["f_star"].get<double>(), f_star, 1e-12 * std::fabs(f_star));
  EXPECT_EQ(pj["graph"]["edges_ijw"].size(), 8u);  // a ring on 8 nodes
}

}  // namespace
}  // namespace pevsched

namespace pevsched {
namespace {

// Without noise and with steps of 0.05..0.2 every run reaches 1e-3 within 1500 iterations (the
// fastest in 31 and 138), and the fastest is not the one that ends nearest F* (a smaller dt
// ends nearer), so the rule "fewest iterations to 1e-3" is told apart from the fallback.
TEST(PevSimSweep, ExpandsEveryRunOverTheCartesianProductAndPicksTheBest) {
  const fs::path dir = Scratch("sweep");
  const fs::path cfg = WriteConfig(dir, Replace(kGood, "  kind: gaussian\n  std: 0.01", "  kind: none"));
  const fs::path out = dir / "out";
  const ShellRun r = RunPevSim("--config " + cfg.string() + " --out " + out.string() +
                             " --no-plots --set termination.max_iterations=1500 --sweep dt=0.05,0.1,0.2 --sweep mu2_clip=0.5,1");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  ASSERT_EQ(summary["runs"].size(), 2u * 3u * 2u);
  std::set<std::pair<double, double>> seen;
  for (const auto& run : summary["runs"])
    seen.insert({run["params"]["dt"].get<double>(), run["params"].value("mu2_clip", 1.0)});
  EXPECT_EQ(seen.size(), 6u);  // sign has no mu2_clip param: its 2 copies per dt coincide here
  // The tuned entry of each dynamics is the run with the fewest iterations to 1e-3, checked
  // against the runs themselves.
  ASSERT_EQ(summary["tuned"].size(), 2u);
  for (const auto& [name, best] : summary["tuned"].items()) {
    int64_t fewest = INT64_MAX;
    double nearest = INFINITY;
    for (const auto& run : summary["runs"]) {
      if (run["dynamics"].get<std::string>() + "/" + run["mode"].get<std::string>() != name) continue;
      if (run["iterations_to_residual"].contains("1e-03"))
        fewest = std::min<int64_t>(fewest, run["iterations_to_residual"]["1e-03"].get<int64_t>());
      nearest = std::min(nearest, std::fabs(run["final_relative_residual"].get<double>()));
    }
    ASSERT_NE(fewest, INT64_MAX) << name << ": no run reached 1e-3, the test checks the fallback only";
    EXPECT_EQ(best["iterations_to_residual"]["1e-03"].get<int64_t>(), fewest) << name;
    EXPECT_GT(std::fabs(best["final_relative_residual"].get<double>()), nearest)
        << name << ": the fastest run is also the nearest, so the two rules are not told apart";
  }
}

// When no run of a dynamics reaches 1e-3 (noise, small steps, 300 iterations: the best reaches
// 1e-2 only), `tuned` falls back to the run with the smallest final residual |F - F*|/|F*|.
// The sweep's order puts that run in the middle (dt = 0.02 ends nearest), neither first nor last.
TEST(PevSimSweep, WhenNoRunReaches1e3TheTunedRunIsTheNearestToTheOptimum) {
  const fs::path dir = Scratch("sweep_fallback");
  const fs::path cfg = WriteConfig(dir, kGood);
  const fs::path out = dir / "out";
  const ShellRun r = RunPevSim("--config " + cfg.string() + " --out " + out.string() +
                             " --no-plots --sweep dt=0.005,0.02,0.01 --sweep mu2_clip=1,0.5");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  ASSERT_EQ(summary["tuned"].size(), 2u);
  for (const auto& [name, best] : summary["tuned"].items()) {
    double nearest = INFINITY;
    std::string nearest_label;
    for (const auto& run : summary["runs"]) {
      if (run["dynamics"].get<std::string>() + "/" + run["mode"].get<std::string>() != name) continue;
      ASSERT_FALSE(run["iterations_to_residual"].contains("1e-03")) << run["label"];
      const double residual = std::fabs(run["final_relative_residual"].get<double>());
      if (residual < nearest) nearest = residual, nearest_label = run["label"].get<std::string>();
    }
    EXPECT_EQ(best["label"].get<std::string>(), nearest_label) << name;
    EXPECT_EQ(best["final_relative_residual"].get<double>(), nearest) << name;
    EXPECT_TRUE(best["iterations_to_residual"]["1e-03"].is_null()) << name;
  }
}

TEST(PevSimSweep, MalformedSweepIsABadInput) {
  const fs::path dir = Scratch("badsweep");
  const fs::path cfg = WriteConfig(dir, kGood);
  const ShellRun r = RunPevSim("--config " + cfg.string() + " --out " + (dir / "out").string() +
                             " --sweep dt");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--sweep"), std::string::npos) << r.output;
}

// A command-line error names the argument, echoes it and says what was expected, and nothing
// is written. `says` are pieces of the message; `not_says` must not appear (the wrong culprit).
void ExpectCliError(const std::string& name, const std::string& args, const std::vector<std::string>& says,
                    const std::vector<std::string>& not_says = {}) {
  const fs::path dir = Scratch(name);
  const ShellRun r = RunPevSim("--no-plots --out " + (dir / "out").string() + " " + args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
  for (const std::string& s : says) EXPECT_NE(r.output.find(s), std::string::npos) << "'" << s << "' in\n" << r.output;
  for (const std::string& s : not_says) EXPECT_EQ(r.output.find(s), std::string::npos) << "'" << s << "' in\n" << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// fleet.yaml has no runs: list, so a --sweep would expand nothing and run once.
TEST(PevSimSweep, ASweepThatExpandsNothingIsRefused) {
  ExpectCliError("sweep_nothing", "--config " + FleetYaml() + " --sweep dt=0.003,0.01",
                 {"--sweep dt=0.003,0.01", "'runs'", "none"});
}

// accel-linear steps by alpha, not dt: sweeping dt over accel-linear runs changes nothing.
TEST(PevSimSweep, ASweptKeyTheDynamicsIgnoreIsRefused) {
  const fs::path dir = Scratch("sweep_ignored_cfg");
  const fs::path cfg = WriteConfig(dir, Replace(Replace(kGood, "dynamics: sign", "dynamics: accel-linear"),
                                                "dynamics: accel-sign", "dynamics: accel-linear"));
  ExpectCliError("sweep_ignored", "--config " + cfg.string() + " --sweep dt=0.01,0.02",
                 {"--sweep dt=0.01,0.02", "ignore dt", "accel-linear", "alpha"});
  // In the config's own sweep: the file, its line and the run entry are named.
  const fs::path own = WriteConfig(dir, Replace(kGood, "  - {dynamics: sign, mode: node, dt: 0.02}",
                                                "  - {dynamics: accel-linear, mode: edge, sweep: {mu1: [0.3, 0.5]}}"));
  ExpectCliError("sweep_ignored_own", "--config " + own.string(),
                 {own.string() + ":15", "runs[0].sweep.mu1", "accel-linear"});
}

// An unknown swept key is the --sweep's error, not the (embedded) config's, with the nearest key.
TEST(PevSimSweep, AnUnknownSweptKeyNamesTheSweepAndTheNearestKey) {
  ExpectCliError("sweep_unknown", "--sweep dtt=0.1,0.2", {"--sweep dtt=0.1,0.2", "unknown key", "did you mean", ".dt?"},
                 {"<embedded"});
}

// A bad --set value names the --set with its value and what was expected, not the line of
// the mapping in the file (fleet.yaml's dynamics: section).
TEST(PevSimConfigErrors, ABadSetValueNamesTheSetAndTheValue) {
  ExpectCliError("set_value", "--config " + FleetYaml() + " --set dynamics.dt=-0.01",
                 {"--set dynamics.dt=-0.01", "'dynamics.dt'", "dt must be finite and > 0"}, {"fleet.yaml:"});
}

TEST(PevSimConfigErrors, AnUnknownKeySuggestsTheNearestKnownKey) {
  const fs::path dir = Scratch("nearest");
  const fs::path cfg = WriteConfig(dir, Replace(kGood, "  topology: ring", "  topology: ring\n  topolgy: star"));
  ExpectCliError("nearest_file", "--config " + cfg.string(), {cfg.string() + ":9", "did you mean network.topology?"});
  ExpectCliError("nearest_set", "--config " + cfg.string() + " --set problem.agnets=3",
                 {"--set problem.agnets=3", "did you mean problem.agents?"});
  // A --set of a section that does not exist: the --set is blamed, with the nearest section.
  ExpectCliError("nearest_section", "--config " + FleetYaml() + " --set dynamcs.dt=0.01",
                 {"--set dynamcs.dt=0.01", "did you mean dynamics?"});
}

// A file that cannot be opened: the key, the path as resolved (against the config's folder, and
// saying so) and the reason.
TEST(PevSimConfigErrors, AMissingFileNamesKeyResolvedPathAndReason) {
  const std::string folder = fs::path(FleetYaml()).parent_path().lexically_normal().string();
  ExpectCliError("missing_file", "--config " + FleetYaml() + " --set fleet.sessions_file=s8.csv",
                 {"--set fleet.sessions_file=s8.csv", "'fleet.sessions_file'", folder + "/s8.csv",
                  "resolved against the config's folder", "No such file or directory"});
  // A data file: its key, the data.dir it was looked up in, the reason.
  ExpectCliError("missing_data", "--config " + FleetYaml() + " --set data.dir=/nonexistent",
                 {"key 'data.", "cannot open /nonexistent/", "in data.dir /nonexistent", "No such file or directory"});
}

}  // namespace
}  // namespace pevsched

namespace pevsched {
namespace {

// Without --config pev-sim runs the embedded copy of config/paper_fig1.yaml: the same runs,
// the same optimum and the same trajectories as with that file given.
TEST(PevSimDefaults, WithoutConfigItRunsTheEmbeddedPaperFig1) {
  const fs::path dir = Scratch("embedded");
  const std::string sets = " --no-plots --set termination.max_iterations=60";
  ShellRun r = RunPevSim("--out " + (dir / "embedded").string() + sets);
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunPevSim("--config " + testing::SourceDir() + "/config/paper_fig1.yaml --out " +
                (dir / "file").string() + sets);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto a = nlohmann::json::parse(std::ifstream(dir / "embedded" / "summary.json"));
  const auto b = nlohmann::json::parse(std::ifstream(dir / "file" / "summary.json"));
  EXPECT_EQ(a["f_star"], b["f_star"]);
  ASSERT_EQ(a["runs"].size(), b["runs"].size());
  ASSERT_GE(a["runs"].size(), 2u);
  for (size_t i = 0; i < a["runs"].size(); ++i) {
    EXPECT_EQ(a["runs"][i]["label"], b["runs"][i]["label"]);
    EXPECT_EQ(a["runs"][i]["f_final"], b["runs"][i]["f_final"]) << a["runs"][i]["label"];
  }
  EXPECT_EQ(ReadText(dir / "embedded" / "trajectory.csv"), ReadText(dir / "file" / "trajectory.csv"));
}

// A runtime failure after every file was staged (here the final rename: a non-empty directory
// sits where the previous --out DIR is moved aside, DIR.old-PID; `exec` keeps the shell's pid)
// exits 1, and leaves the previous DIR exactly as it was and no staging directory behind.
TEST(PevSimDefaults, ARuntimeFailureExitsOneAndLeavesThePreviousOutputWhole) {
  const fs::path dir = Scratch("runtime_failure");
  const fs::path out = dir / "out";
  ShellRun r = RunPevSim("--out " + out.string() + " --no-plots --set termination.max_iterations=40");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string before = ReadText(out / "summary.json");
  const ShellRun blocked = testing::Shell("sh -c 'mkdir -p " + out.string() + ".old-$$/blocker && exec " +
                                          testing::Tool("pev-sim") + " --out " + out.string() +
                                          " --no-plots --set termination.max_iterations=50'");
  EXPECT_EQ(blocked.code, 1) << blocked.output;
  EXPECT_NE(blocked.output.find("cannot write"), std::string::npos) << blocked.output;
  EXPECT_EQ(ReadText(out / "summary.json"), before);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".staging-"), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace pevsched
