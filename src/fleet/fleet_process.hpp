#pragma once
// What every fleet service does the same way: read the fleet config and the state directory
// into horizon k, publish LCM types on a Bus, report exit codes and message statistics.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/fleet_channels.hpp"
#include "fleet/fleet_inbox.hpp"
#include "fleet/negotiation_options.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/horizon/fleet_horizon.hpp"
#include "transport/fleet_key.hpp"
#include "transport/bus.hpp"
#include "protocol/codec.hpp"  // PublishMessage: the one checked publish path

namespace pevsched {

// Documented exit codes of pev-station, pev-grid and pev-benchmark (docs/fleet.md "Fleet (one horizon over LCM)").
enum class ServiceExit {
  kOk = 0,
  kFailure = 1,          // runtime failure (bus unusable, Ipopt failed, cannot write)
  kBadInput = 2,         // config, state file or command line
  kNoHorizon = 3,        // the horizon never started (grid or stations silent at start-up)
  kNotCommitted = 4,     // no balanced plan: the previous plan stays in force
  kGridSilent = 5,       // a station lost the grid agent mid-horizon
};
const char* ToString(ServiceExit code);
inline int ExitWith(ServiceExit code) { return static_cast<int>(code); }

struct FleetProcess {
  FleetHorizon horizon;
  // What the horizon was built from: the scenario's sessions, the stations' specs and the
  // energy each session received before k (from every station's state file).
  std::vector<Session> sessions;
  std::vector<StationSpec> station_specs;
  FleetState state;
  FleetConfig config;  // what it was read from (chargers.source: ocpp writes the station's commit)
  std::shared_ptr<const FleetData> data;  // and the data (a station rebuilds under the grid's signal)
  std::string lcm_url;
  bool agent_groups = true;  // lcm.agent_groups
  FleetChannels channels;
  NegotiationOptions negotiation;
  SecurityOptions security;
  std::optional<PartyKeys> keys;  // this party's key file, when security.auth is required (fleet_auth.hpp)
};

// Reads the fleet config (with key=value overrides), every station state in state_dir, and
// builds horizon k (k < 0: the config's fleet.horizon). Throws ConfigError on bad input.
FleetProcess LoadFleetProcess(const std::string& config_path,
                              const std::vector<std::string>& overrides, int64_t k,
                              const std::string& state_dir);

// One signal per horizon (docs/openadr.md "One signal per horizon"): every process reads the
// signal file on its own, and a poll landing between the grid's read and a station's would give
// them different signals. A station plans with the one the grid announced: when the announcement's
// signal (AnnouncedSignal) differs from fp's own read in any slot, fp->horizon is rebuilt from
// the same config, data, sessions and state with the announced signal on its slots (the one
// builder, so the prices of a grid_signal station follow the same rule as the grid's). Returns
// how many slots differed (0: they agreed, nothing changed; always 0 with grid.signals: file).
// Throws ConfigError if the rebuild fails (it cannot on inputs that built the horizon once).
int AdoptAnnouncedSignal(const pev::horizon_t& announcement, FleetProcess* fp);

// Sender `self`'s inbox identity for horizon h (the benchmark is kBenchmarkSender).
inline InboxIdentity InboxFor(const FleetHorizon& h, int self) {
  return InboxIdentity{h.fleet_id, h.horizon_id, self, h.stations + 1, h.problem.slots, &h};
}

// What every session reports: its exit code, the fields of its stats file (which adds
// messages_received and messages_dropped: `received` and `drops`) and its inbox's counts.
struct SessionReport {
  ServiceExit exit = ServiceExit::kFailure;
  nlohmann::json stats = nlohmann::json::object();
  DropCounters drops;
  int64_t received = 0;

  void Close(ServiceExit code, const FleetInbox& inbox) {
    exit = code;
    drops = inbox.drops();
    received = inbox.received();
  }
};

// The agents taking part, from the start announcement: its stations, and the grid agent (last).
inline std::vector<int8_t> Participants(const pev::horizon_t& start) {
  std::vector<int8_t> present(start.present.begin(), start.present.end());
  present.push_back(1);
  return present;
}

// Writes DIR/NAME.json with the inbox's counters and the given extra fields (JSON text).
void WriteServiceStats(const std::string& dir, const std::string& name, const FleetInbox& inbox,
                       const std::string& extra_json_object);

// Handles the bus until `done()` or the timeout; returns done().
template <class Done>
bool HandleUntil(Bus& bus, int timeout_ms, Done done);

// Handles the bus until `done()`, or until `progress()` (a count of what has arrived) has not
// moved for quiet_ms; returns done(). A barrier that waits as long as its parties keep coming:
// on a loaded host a large fleet takes longer to start (or to finish) than any fixed timeout
// chosen for a small one, and a party that is still arriving is not a dead one.
template <class Done, class Progress>
bool HandleWhileProgressing(Bus& bus, int quiet_ms, Progress progress, Done done);

}  // namespace pevsched

#include "fleet/fleet_process_inl.hpp"

namespace pevsched {

// True at most once per period: for messages repeated while waiting (announcements, problems,
// allocations), so a busy bus does not turn a retry into a flood.
class RetryTimer {
 public:
  explicit RetryTimer(int period_ms) : period_(period_ms) {}
  bool Due() {
    const auto now = std::chrono::steady_clock::now();
    if (fired_ && now - last_ < std::chrono::milliseconds(period_)) return false;
    fired_ = true;
    last_ = now;
    return true;
  }

 private:
  int period_;
  bool fired_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace pevsched
