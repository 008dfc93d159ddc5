#pragma once
// Output paths for pev-logger: strftime fields (local time at file creation) and "{n}", the
// rotation index from 0.
#include <ctime>
#include <string>

namespace pevsched::logger {

// The path for file number n opened at time t; empty if strftime fails (an over-long result).
std::string ExpandPathPattern(const std::string& pattern, std::time_t t, int n);

// True if the pattern contains "{n}": without it rotated files would overwrite each other.
bool HasRotationIndex(const std::string& pattern);

}  // namespace pevsched::logger
