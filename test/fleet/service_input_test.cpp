// The services' bad input: exit 2, naming the file, the line and the key; nothing written.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fleet_harness.hpp"

namespace pevsched::fleet_test {
namespace {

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

}  // namespace
}  // namespace pevsched::fleet_test
