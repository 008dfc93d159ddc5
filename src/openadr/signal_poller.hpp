#pragma once
// pev-signals' work (docs/openadr.md "The signal path"): one poll of the VTN into the signal file,
// and the report of each committed slot.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "openadr/vtn_client.hpp"
#include "signal_file/signal_file.hpp"

namespace pevsched {

// One poll: on an answer the events are read with `rules`, every refused one named in
// file->rejected (and counted), the accepted ones plus the last good version of each refused
// one kept in force, and fetched_unix_s set to `now_unix_s`; without an answer only
// polls_failed and last_error change, so the last good signal stays. Returns whether the VTN answered.
bool PollOnce(VtnClient& vtn, const EventRules& rules, double now_unix_s, SignalFile* file);

// A slot every station has applied, from the stations' state files (pev/state/station_state.hpp).
struct CommittedSlotReport {
  int64_t slot = -1;
  double planned_kw = 0.0;   // sum over stations of the plan in force's power at the slot
  double applied_kw = 0.0;   // sum of what the stations recorded applying in that slot
  int stations_applied = 0, stations = 0;
  std::string event_id;      // set by the caller: the event whose cap was in force
};

// Every slot after `after` that all `stations` have applied and whose plan in force their files
// still keep, oldest first; it stops at the first slot a station has not applied yet.
std::vector<CommittedSlotReport> SlotsToReport(const std::string& state_dir, int stations, int64_t after);

// The /reports body for a slot starting at `start_unix_s`.
nlohmann::json ReportJson(const CommittedSlotReport& r, int64_t fleet_id, double start_unix_s);

}  // namespace pevsched
