#pragma once
// lcm-logger's --disk-quota: the free space to leave on the log's disk. Sizes are read as
// lcm-logger reads them: a number, optional spaces and a unit, case-insensitive; B is bytes,
// K M G T P E and Ki Mi ... (with an optional B: KiB) are powers of 1024, KB MB GB TB PB EB
// powers of 1000. A unit is required.
#include <cstdint>
#include <optional>
#include <string>

namespace pevsched::logger {

// Bytes, or nullopt if `text` is not such a size (or is 0 or negative).
std::optional<int64_t> ParseDiskSize(const std::string& text);

// Bytes free to unprivileged users on the file system holding `directory`; -1 if unknown.
int64_t FreeDiskBytes(const std::string& directory);

}  // namespace pevsched::logger
