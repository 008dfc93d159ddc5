#include "logger/path_pattern.hpp"

#include <vector>

namespace pevsched::logger {

std::string ExpandPathPattern(const std::string& pattern, std::time_t t, int n) {
  // "{n}" first, so a '%' in the index cannot be taken for a strftime field (it has none anyway).
  std::string with_index;
  for (size_t i = 0; i < pattern.size();) {
    if (pattern.compare(i, 3, "{n}") == 0) {
      with_index += std::to_string(n);
      i += 3;
    } else {
      with_index += pattern[i++];
    }
  }
  if (with_index.empty()) return {};
  std::tm tm{};
  localtime_r(&t, &tm);
  // strftime returns 0 both for "too long" and for an empty result; a non-empty pattern with a
  // trailing space keeps the two apart.
  const std::string format = with_index + " ";
  std::vector<char> buf(format.size() * 4 + 256);
  const size_t len = std::strftime(buf.data(), buf.size(), format.c_str(), &tm);
  if (len == 0) return {};
  return std::string(buf.data(), len - 1);
}

bool HasRotationIndex(const std::string& pattern) {
  return pattern.find("{n}") != std::string::npos;
}

}  // namespace pevsched::logger
