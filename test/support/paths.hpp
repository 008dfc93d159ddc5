#pragma once
// Where the tests find the source tree and the built tools. ctest passes only the first
// ENVIRONMENT entry through gtest_discover_tests, so the paths are compiled in
// (PEV_SOURCE_DIR_DEFAULT, PEV_BIN_DIR_DEFAULT, test/CMakeLists.txt); the environment still
// wins when set.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace pevsched::testing {

inline std::string SourceDir() {
  const char* s = std::getenv("PEV_SOURCE_DIR");
  return s ? s : PEV_SOURCE_DIR_DEFAULT;
}
inline std::string BinDir() {
  const char* b = std::getenv("PEV_BIN_DIR");
  return b ? b : PEV_BIN_DIR_DEFAULT;
}
// A built binary of BinDir(), e.g. Tool("pev-sim").
inline std::string Tool(const std::string& name) { return BinDir() + "/" + name; }

// The shipped inputs: config/data and the default fleet.
inline std::filesystem::path DataDir() { return std::filesystem::path(SourceDir()) / "config" / "data"; }
inline std::string FleetYaml() { return SourceDir() + "/config/fleet.yaml"; }

}  // namespace pevsched::testing
