// pev-sim and pev-scenario on config/fleet.yaml, run as a user runs them (binaries from
// PEV_BIN_DIR): a short horizon run converges and writes the documented files; bad input
// exits 2 naming the file, line and key; the scenario generator reproduces the shipped file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "pev_test_util.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

using testing::ShellRun;
using testing::RunTool;

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(testing::ReadText(p)); }

TEST(PevSimFleet, DefaultHorizonConvergesAndWritesEveryFile) {
  const fs::path out = testing::Scratch("sim_fleet") / "out";
  // The default budget (3000), as a user runs it: the table of docs/pev-sim.md "PEV horizon in pev-sim"
  // promises 1e-2 from the start (fill start), 1e-3 within about 130 iterations, 1e-4 reached
  // (at 796) and a chattering floor of 1e-4…2e-3 (8e-4 at the end); a 10x worse floor, a
  // start that is not the fill start or a slower approach fails here.
  const ShellRun r = RunTool("pev-sim", "--config " + testing::FleetYaml() + " --out " + out.string() + " --no-plots");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"summary.json", "trajectory.csv", "problem.json", "states.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const nlohmann::json s = ReadJson(out / "summary.json");
  const double f_star = s["f_star"].get<double>();
  EXPECT_TRUE(std::isfinite(f_star));
  EXPECT_GT(f_star, 0.0);
  EXPECT_EQ(s["ipopt_status"], "solved");
  EXPECT_EQ(s["agents"], 41);
  EXPECT_EQ(s["slots"], 96);
  ASSERT_EQ(s["runs"].size(), 1u);
  const auto& run = s["runs"][0];
  EXPECT_EQ(run["dynamics"], "adaptive-sign");
  EXPECT_EQ(run["mode"], "edge");
  EXPECT_LT(std::fabs(run["final_relative_residual"].get<double>()), 3e-3);
  ASSERT_TRUE(run["iterations_to_residual"].contains("1e-03")) << run.dump();
  EXPECT_LE(run["iterations_to_residual"]["1e-03"].get<int>(), 400);
  EXPECT_LE(run["iterations_to_residual"]["1e-02"].get<int>(), 10);
  ASSERT_TRUE(run["iterations_to_residual"].contains("1e-04")) << run.dump();
  EXPECT_LE(run["iterations_to_residual"]["1e-04"].get<int>(), 2000);
  EXPECT_EQ(run["iterations"], 3000);
  EXPECT_LT(run["max_feasibility_error"].get<double>(), 1e-9) << "edge accounting stays balanced under noise";
  EXPECT_EQ(s["noise"]["kind"], "gaussian");
  EXPECT_EQ(s["fleet"]["horizon"], 64);
  EXPECT_EQ(s["fleet"]["stations"], 40);
  EXPECT_GE(s["fleet"]["capacity_binding_slots_star"].get<int>(), 0);

  const nlohmann::json p = ReadJson(out / "problem.json");
  ASSERT_EQ(p["agents"].size(), 41u);
  EXPECT_EQ(p["agents"][0]["family"], "pev_station");
  EXPECT_TRUE(p["agents"][0].contains("active_slots"));
  EXPECT_EQ(p["agents"][0]["price_per_kwh"].size(), 96u);
  EXPECT_EQ(p["agents"][40]["family"], "grid");
  EXPECT_EQ(p["agents"][40]["mode"], "capacity");
  EXPECT_EQ(p["agents"][40]["active_slots"].size(), 96u);
  EXPECT_EQ(p["graph"]["nodes"], 41);
}

TEST(PevSimFleet, HorizonOverride) {
  const fs::path out = testing::Scratch("sim_fleet_k") / "out";
  const ShellRun r = RunTool("pev-sim", "--config " + testing::FleetYaml() + " --out " + out.string() +
                                      " --no-plots --set fleet.horizon=72 --set termination.max_iterations=50");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadJson(out / "summary.json")["fleet"]["horizon"], 72);
}

TEST(PevSimFleet, BadFleetKeyExitsTwoNamingFileLineAndKey) {
  const fs::path dir = testing::Scratch("sim_fleet_bad");
  std::string text = testing::ReadText(testing::FleetYaml());
  text.replace(text.find("  stations: 40\n"), 15, "  stations: 40\n  horizon_slot: 3\n");
  const fs::path cfg = dir / "fleet.yaml";
  testing::WriteText(cfg, text);
  const ShellRun r = RunTool("pev-sim", "--config " + cfg.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + text.find("horizon_slot"), '\n'));
  EXPECT_NE(r.output.find(cfg.string() + ":" + std::to_string(line)), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'fleet.horizon_slot'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(PevSimFleet, ScenarioGeneratorReproducesTheShippedSessions) {
  const fs::path out = testing::Scratch("scenario") / "sessions.csv";
  ShellRun r = RunTool("pev-scenario", "--config " + testing::FleetYaml() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto fresh = testing::NaiveCsvRows(out);
  const auto shipped = testing::NaiveCsvRows(testing::DataDir() / "default_sessions.csv");
  EXPECT_FALSE(shipped.empty());
  EXPECT_EQ(fresh, shipped);
  // The weekend and workplace scenarios, by the commands config/data/SOURCES.md gives.
  for (const auto& [file, sets] : {std::pair{"weekend_sessions.csv", " --set fleet.start=2023-06-10T00:00"},
                                   std::pair{"workplace_sessions.csv", " --set sessions.charger_kind=workplace"}}) {
    r = RunTool("pev-scenario", "--config " + testing::FleetYaml() + " --out " + out.string() + sets);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(testing::NaiveCsvRows(out), testing::NaiveCsvRows(testing::DataDir() / file)) << file;
  }
  r = RunTool("pev-scenario", "--config " + testing::FleetYaml() + " --out " + out.string() +
                              " --set sessions.charger_kind=garage");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("sessions.charger_kind"), std::string::npos) << r.output;
  r = RunTool("pev-scenario", "--bogus");
  EXPECT_EQ(r.code, 2) << r.output;
}

}  // namespace
}  // namespace pevsched
