#pragma once
// Reading and writing whole files in tests, with no code of the project in between.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace pevsched::testing {

// The file's bytes ("" when it cannot be opened).
inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

inline void WriteText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// The file as JSON; a missing file is a test failure and null.
inline nlohmann::json ReadJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return in.good() ? nlohmann::json::parse(in) : nlohmann::json();
}

// The file's size in bytes, 0 when it does not exist.
inline std::uintmax_t SizeOr0(const std::filesystem::path& p) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(p, ec);
  return ec ? 0 : n;
}

}  // namespace pevsched::testing
