#pragma once
// Shared helpers of the PEV tests: where the sources and binaries are, running a binary, and a
// deliberately naive CSV reader so expectations are computed without the code under test.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace pevsched::testing {

inline std::filesystem::path SourceDir() {
  const char* dir = std::getenv("PEV_SOURCE_DIR");
  return dir ? std::filesystem::path(dir) : std::filesystem::path(PEV_DEFAULT_SOURCE_DIR);
}
inline std::string BinDir() {
  const char* dir = std::getenv("PEV_BIN_DIR");
  return dir ? dir : PEV_DEFAULT_BIN_DIR;
}
inline std::filesystem::path DataDir() { return SourceDir() / "config" / "data"; }
inline std::string FleetYaml() { return (SourceDir() / "config" / "fleet.yaml").string(); }

inline std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("pev_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A binary of PEV_BIN_DIR run as a user runs it, stdout and stderr together.
struct Result {
  int code;
  std::string output;
};

inline Result RunTool(const std::string& tool, const std::string& args) {
  const std::string cmd = BinDir() + "/" + tool + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline void WriteText(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Rows of comma-separated fields, quotes and CR stripped, '#' lines and the header skipped.
inline std::vector<std::vector<std::string>> NaiveCsvRows(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  bool header = true;
  for (std::string line; std::getline(in, line);) {
    std::string clean;
    for (char c : line)
      if (c != '"' && c != '\r') clean += c;
    if (clean.empty() || clean[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream ss(clean);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

}  // namespace pevsched::testing
