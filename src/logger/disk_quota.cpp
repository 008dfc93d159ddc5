#include "logger/disk_quota.hpp"

#include <sys/statvfs.h>

#include <cctype>
#include <cmath>
#include <cstdlib>

namespace pevsched::logger {

std::optional<int64_t> ParseDiskSize(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(value) || value <= 0) return std::nullopt;
  std::string unit(end);
  unit.erase(0, unit.find_first_not_of(' '));
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (unit.empty() || unit.size() > 3) return std::nullopt;
  const std::string powers = "KMGTPE";
  double scale = 1;
  if (unit != "B") {
    const size_t power = powers.find(unit[0]);
    if (power == std::string::npos) return std::nullopt;
    double base = 1024;
    if (unit.size() >= 2) {
      if (unit == std::string(1, unit[0]) + "B") base = 1000;
      else if (unit[1] != 'I' || (unit.size() == 3 && unit[2] != 'B')) return std::nullopt;
    }
    scale = std::pow(base, static_cast<double>(power + 1));
  }
  const double bytes = value * scale;
  if (bytes < 1 || bytes >= 9.2e18) return std::nullopt;
  return static_cast<int64_t>(bytes);
}

int64_t FreeDiskBytes(const std::string& directory) {
  struct statvfs fs {};
  if (::statvfs(directory.c_str(), &fs) != 0) return -1;
  // f_frsize, not f_bsize: the unit f_bavail counts in.
  return static_cast<int64_t>(fs.f_frsize) * static_cast<int64_t>(fs.f_bavail);
}

}  // namespace pevsched::logger
