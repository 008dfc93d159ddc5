// The commit a station hands its charger endpoint: STATE_DIR/commit_<station>.json, written
// atomically by its one writer (the station, pev-declare --commit, or a test), polled by
// pev-charger. {"start_utc": <slot boundary, epoch s>, "slot_seconds": 900, "x_kw": [...]}.
// docs/ocpp.md "Commits".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pevsched::charger {

// The station's committed plan, from its slot boundary on (docs/ocpp.md "Commits").
struct Commit {
  int64_t start_utc = 0;
  int slot_seconds = 900;
  std::vector<double> x_kw;
};

std::string CommitPath(const std::string& dir, int station);
// Throws ConfigError (file, line, key) on a malformed file.
Commit ReadCommit(const std::string& path);
void WriteCommit(const std::string& path, const Commit& commit);

}  // namespace pevsched::charger
