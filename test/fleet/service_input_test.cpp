// The services' bad input: exit 2, naming the file, the line and the key; nothing written.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/fleet_harness.hpp"

namespace pevsched::fleet_test {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(FleetServices, BadConfigExitsTwoNamingFileLineAndKey) {
  const fs::path dir = Scratch("bad_config");
  std::ifstream in(SourceDir() + "/config/fleet.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string anchor = "  stations: 40\n";
  const auto at = yaml.find(anchor);
  ASSERT_NE(at, std::string::npos);
  yaml.insert(at + anchor.size(), "  statoins: 41\n");
  int line = 1;
  for (size_t k = 0; k < at + anchor.size(); ++k) line += yaml[k] == '\n';
  // The config's data paths are relative to it: write it beside the real one's data.
  const fs::path cfg = fs::path(SourceDir()) / "config" / ("bad_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(cfg) << yaml;
  for (const std::string service : {"pev-station --station 0", "pev-grid", "pev-benchmark"}) {
    const ShellRun r = Shell(BinDir() + "/" + service + " --config " + cfg.string() + " --state " +
                             (dir / "state").string() + " --out " + (dir / "out").string());
    EXPECT_EQ(r.code, 2) << service << ": " << r.output;
    EXPECT_NE(r.output.find(cfg.string() + ":" + std::to_string(line)), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("'fleet.statoins'"), std::string::npos) << r.output;
  }
  fs::remove(cfg);
  EXPECT_FALSE(fs::exists(dir / "state"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(FleetServices, BadFlagsExitTwo) {
  const std::string cfg = SourceDir() + "/config/fleet.yaml";
  EXPECT_EQ(Shell(BinDir() + "/pev-station --config " + cfg + " --station 99").code, 2);
  EXPECT_EQ(Shell(BinDir() + "/pev-station --config " + cfg).code, 2);  // --station is required
  EXPECT_EQ(Shell(BinDir() + "/pev-grid --config " + cfg + " --loss 2").code, 2);
  EXPECT_EQ(Shell(BinDir() + "/pev-grid --config /nonexistent.yaml").code, 2);
}

// security.auth: required (the default): no key file, a key file others can read, or another
// party's, is bad input.
TEST(FleetServices, MissingExposedOrForeignKeyFileExitsTwoNamingIt) {
  const fs::path dir = Scratch("bad_key");
  const std::string cfg = SourceDir() + "/config/fleet.yaml";
  const fs::path state = dir / "state", keys = state / "keys";
  fs::create_directories(state);
  constexpr int n = 40;  // config/fleet.yaml's fleet.stations
  const std::string args = " --config " + cfg + " --state " + state.string() + " --lcm-url bogus://nowhere";
  // Each service and the file it reads: its own, the grid's for the benchmark (the grid operator's).
  const std::vector<std::pair<std::string, std::string>> services = {
      {"pev-station --station 0", "station_0.key"}, {"pev-grid", "grid.key"}, {"pev-benchmark", "grid.key"}};
  for (const auto& [service, file] : services) {
    const ShellRun r = Shell(BinDir() + "/" + service + args);
    EXPECT_EQ(r.code, 2) << service << ": " << r.output;
    EXPECT_NE(r.output.find((keys / file).string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("pev-keygen"), std::string::npos) << r.output;
  }
  // pev-keygen writes them 0600 and never replaces them.
  ASSERT_EQ(Shell(BinDir() + "/pev-keygen --stations " + std::to_string(n) + " " + keys.string()).code, 0);
  const fs::path grid = keys / "grid.key";
  EXPECT_EQ(fs::status(grid).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  const std::string first = ReadText(grid.string());
  EXPECT_EQ(Shell(BinDir() + "/pev-keygen --stations " + std::to_string(n) + " " + keys.string()).code, 2);
  EXPECT_EQ(ReadText(grid.string()), first);
  EXPECT_EQ(Shell(BinDir() + "/pev-keygen --check " + grid.string()).code, 0);
  // With the files in place, the services get past them: to the bus, which is bogus (exit 1).
  for (const auto& [service, file] : services) EXPECT_EQ(Shell(BinDir() + "/" + service + args).code, 1) << service;
  fs::permissions(grid, fs::perms::group_read | fs::perms::others_read, fs::perm_options::add);
  for (const std::string service : {"pev-grid", "pev-benchmark"}) {
    const ShellRun r = Shell(BinDir() + "/" + service + args);
    EXPECT_EQ(r.code, 2) << service << ": " << r.output;
    EXPECT_NE(r.output.find("0644"), std::string::npos) << r.output;
  }
  // --key names another file: station 1's is not station 0's, nor a 3-station fleet's.
  const ShellRun wrong = Shell(BinDir() + "/pev-station --station 0" + args + " --key " + (keys / "station_1.key").string());
  EXPECT_EQ(wrong.code, 2) << wrong.output;
  EXPECT_NE(wrong.output.find("party 0"), std::string::npos) << wrong.output;
  const fs::path small = dir / "small";
  ASSERT_EQ(Shell(BinDir() + "/pev-keygen --stations 3 " + small.string()).code, 0);
  EXPECT_EQ(Shell(BinDir() + "/pev-grid" + args + " --key " + (small / "grid.key").string()).code, 2);
  EXPECT_EQ(Shell(BinDir() + "/pev-station --station 0" + args + " --key " + (keys / "station_0.key").string()).code, 1);
  fs::remove(grid);
  EXPECT_EQ(Shell(BinDir() + "/pev-grid" + args + " --set security.auth=off").code, 1);
}

}  // namespace
}  // namespace pevsched::fleet_test
