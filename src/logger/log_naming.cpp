#include "logger/log_naming.hpp"

#include <filesystem>
#include <vector>

#include <fmt/format.h>

namespace pevsched::logger {

std::string Strftime(const std::string& pattern, std::time_t t) {
  if (pattern.empty()) return {};
  std::tm tm{};
  localtime_r(&t, &tm);
  // strftime returns 0 both for "too long" and for an empty result; a trailing space keeps the
  // two apart.
  const std::string format = pattern + " ";
  std::vector<char> buf(format.size() * 4 + 256);
  const size_t len = std::strftime(buf.data(), buf.size(), format.c_str(), &tm);
  if (len == 0) return {};
  return std::string(buf.data(), len - 1);
}

std::optional<std::string> LogNamer::Next(std::time_t t, std::string* error) {
  const std::string prefix = options_.strftime ? Strftime(options_.file, t) : options_.file;
  if (prefix.empty()) {
    *error = "FILE '" + options_.file + "' expands to nothing";
    return std::nullopt;
  }
  if (prefix != prefix_) next_number_ = 0;
  prefix_ = prefix;
  std::error_code ec;
  if (options_.increment) {
    std::string name;
    do {
      name = fmt::format("{}.{:02d}", prefix, next_number_++);
    } while (std::filesystem::exists(name, ec));
    return name;
  }
  if (!options_.force && !options_.append && std::filesystem::exists(prefix, ec)) {
    *error = "refusing to overwrite existing file '" + prefix + "' (-f overwrites, -a appends, -i picks a new name)";
    return std::nullopt;
  }
  return prefix;
}

}  // namespace pevsched::logger
