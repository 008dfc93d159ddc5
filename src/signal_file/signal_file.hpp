#pragma once
// The signal file (docs/openadr.md "The signal path"): pev-signals writes it atomically after
// every poll, every horizon reads it. It holds the events in force (the last good version of
// each), when the VTN last answered, and what the last poll refused.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grid_signal/openadr_events.hpp"
#include "grid_signal/signal_options.hpp"

namespace pevsched {

struct SignalFile {
  std::string program, program_id;
  double fetched_unix_s = kNoValue;     // the last poll the VTN answered; NaN: never
  std::vector<nlohmann::json> events;   // in force (accepted, or the last good version)
  std::vector<RejectedEvent> rejected;  // by the last poll that got an answer
  int64_t rejected_total = 0, polls_ok = 0, polls_failed = 0;
  std::string last_error;               // of the last failed poll, "" after a good one
};

nlohmann::json ToJson(const SignalFile& f);
// Throws ConfigError naming the file, line and key.
SignalFile ReadSignalFile(const std::string& path);
void WriteSignalFile(const std::string& path, const SignalFile& f);

// A horizon's view of the signal: the events in force read with the config's rules, the policy,
// and the two times staleness compares.
struct LoadedSignal {
  bool enabled = false;      // grid.signals: openadr3
  std::string file;
  std::vector<SignalEvent> events;
  SignalPolicy policy;
  double fetched_unix_s = kNoValue;
  double now_unix_s = kNoValue;  // when the horizon read the file
  std::string fallback_tariff;
  // The grid's announcement of slots announced_from.. (a station adopting it, docs/openadr.md
  // "One signal per horizon"); -1: none. SignalOnSlots answers from it for the slots it covers.
  int64_t announced_from = -1;
  SlotSignal announced;
};

// Reads the signal file at `now_unix_s`. A file that does not exist yet (pev-signals has not
// answered once) gives no events and a stale signal: the safe cap. Throws ConfigError when the
// file is not a signal file, or when an event in it no longer passes the rules.
LoadedSignal LoadSignal(const OpenAdrOptions& options, double now_unix_s);

}  // namespace pevsched
