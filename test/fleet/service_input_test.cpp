// The services' bad input: exit 2, naming the file, the line and the key; nothing written.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fleet_harness.hpp"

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

// security.auth: required (the default): no key, or a key others can read, is bad input.
TEST(FleetServices, MissingOrExposedFleetKeyExitsTwoNamingTheKeyFile) {
  const fs::path dir = Scratch("bad_key");
  const std::string cfg = SourceDir() + "/config/fleet.yaml";
  const fs::path state = dir / "state";
  fs::create_directories(state);
  const std::string key = (state / "fleet.key").string();
  const std::string args = " --config " + cfg + " --state " + state.string() + " --lcm-url bogus://nowhere";
  const std::vector<std::string> services = {"pev-station --station 0", "pev-grid", "pev-benchmark"};
  for (const std::string& service : services) {
    const ShellRun r = Shell(BinDir() + "/" + service + args);
    EXPECT_EQ(r.code, 2) << service << ": " << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("pev-keygen"), std::string::npos) << r.output;
  }
  // pev-keygen writes it 0600 and never replaces it.
  ASSERT_EQ(Shell(BinDir() + "/pev-keygen " + key).code, 0);
  EXPECT_EQ(fs::status(key).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  const std::string first = ReadText(key);
  EXPECT_EQ(Shell(BinDir() + "/pev-keygen " + key).code, 2);
  EXPECT_EQ(ReadText(key), first);
  // With the key in place, the services get past it: to the bus, which is bogus (exit 1).
  for (const std::string& service : services) EXPECT_EQ(Shell(BinDir() + "/" + service + args).code, 1) << service;
  fs::permissions(key, fs::perms::group_read | fs::perms::others_read, fs::perm_options::add);
  for (const std::string& service : services) {
    const ShellRun r = Shell(BinDir() + "/" + service + args);
    EXPECT_EQ(r.code, 2) << service << ": " << r.output;
    EXPECT_NE(r.output.find("0644"), std::string::npos) << r.output;
  }
  // --key names another file; security.auth: off needs none.
  const std::string other = (dir / "other.key").string();
  ASSERT_EQ(Shell(BinDir() + "/pev-keygen " + other).code, 0);
  EXPECT_EQ(Shell(BinDir() + "/pev-grid" + args + " --key " + other).code, 1);
  fs::remove(key);
  EXPECT_EQ(Shell(BinDir() + "/pev-grid" + args + " --set security.auth=off").code, 1);
}

}  // namespace
}  // namespace pevsched::fleet_test
