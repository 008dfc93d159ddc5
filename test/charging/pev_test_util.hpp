#pragma once
// The PEV tests' own helper: a deliberately naive CSV reader, so expectations are computed
// without the code under test. Paths, scratch directories and runners are test/support's.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/run.hpp"
#include "support/scratch.hpp"

namespace pevsched::testing {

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
