#pragma once
// pev-signals' work (docs/openadr.md "The signal path"): one poll of the VTN into the signal file,
// and the report of each committed slot.
#include <cstdint>
#include <optional>
#include <string>

#include "openadr/vtn_client.hpp"
#include "signal_file/signal_file.hpp"

namespace pevsched {

// One poll: on an answer the events are read with `rules`, every refused one named in
// file->rejected (and counted), the accepted ones plus the last good version of each refused
// one kept in force, and fetched_unix_s set to `now_unix_s`; without an answer only
// polls_failed and last_error change, so the last good signal stays. Returns whether the VTN answered.
bool PollOnce(VtnClient& vtn, const EventRules& rules, double now_unix_s, SignalFile* file);

// The slot a horizon committed, from STATE/grid.json and the stations' files.
struct CommittedSlotReport {
  int64_t slot = -1;
  double planned_kw = 0.0;   // sum over stations of the committed plan's slot 0
  double applied_kw = 0.0;   // sum of what the stations recorded applying in that slot
  int stations_applied = 0, stations = 0;
  std::string event_id;      // the event whose cap was in force, else the first event in force
};

// Reads STATE/grid.json and STATE/station_<i>.json; nullopt when there is no committed plan yet.
std::optional<CommittedSlotReport> ReadCommittedSlot(const std::string& state_dir, int stations,
                                                      const SignalFile& file);

// The /reports body for a slot starting at `start_unix_s`.
nlohmann::json ReportJson(const CommittedSlotReport& r, int64_t fleet_id, double start_unix_s);

}  // namespace pevsched
