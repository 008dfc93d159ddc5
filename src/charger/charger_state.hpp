// What pev-charger knows about its charger's sessions, kept in STATE_DIR/charger_<station>.json
// (pev-charger is its one writer; written atomically: temp file, fsync, rename). A restarted
// endpoint reloads it, so a SIGKILL loses no session and counts no energy twice: energy is
// always register - meterStart of the transaction, never a sum of increments.
// docs/ocpp.md "Sessions and the state file".
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace pevsched::charger {

struct Transaction {
  std::string id;              // 1.6: the integer we assigned, as text; 2.0.1: the charger's
  int connector = 1;           // connectorId (1.6) / evseId (2.0.1)
  int64_t started_utc = 0;
  double meter_start_wh = -1;  // < 0: not known yet (2.0.1 may start without a reading)
  double register_wh = -1;     // the newest register reading
  int64_t register_utc = 0;    // its timestamp (older readings, e.g. replays, are ignored)
  int64_t ended_utc = 0;       // 0 while the EV is plugged in
  int64_t departure_utc = 0;   // declared or defaulted
  double need_wh = 0;          // energy the EV asks for
  std::string needs_source = "default";  // "charger" (NotifyEVChargingNeeds), "declared", "default"
  double ev_max_w = 0;         // the EV's AC limit: declared, or evMaxCurrent of its needs; 0 = not known
  int profile_id = 0;          // one per transaction (docs/ocpp.md "Profiles")
  int over_limit_samples = 0;  // consecutive meter samples above it (docs/ocpp.md "Ignored profiles")
  bool uncontrolled = false;   // ignored its profile: treat its full power as reserved
  // Every register reading kept (its start's too), by timestamp: what the meters saw per slot
  // (fleet/ocpp_sessions.hpp OcppMeteredFleetKw), scored by pev-day on an OCPP day.
  std::map<int64_t, double> readings;

  double EnergyWh() const { return meter_start_wh >= 0 && register_wh >= meter_start_wh ? register_wh - meter_start_wh : 0; }
  bool Open() const { return ended_utc == 0; }
  bool operator==(const Transaction&) const = default;
};

struct ChargerState {
  int station = 0;
  std::string charge_point_id;
  int64_t next_transaction_id = 1;  // 1.6 ids are ours to give
  int next_profile_id = 100;
  // The charger has been seen holding a zero limit while its EV still asked for energy, and no
  // transaction since was marked uncontrolled. Until then, with chargers.reserve_unverified,
  // the horizons reserve its full power while it has an open transaction, so a charger that
  // ignores profiles from its first one is inside P(t) too: docs/ocpp.md "Faults keep the feeder safe".
  bool verified = false;
  std::map<std::string, Transaction> transactions;  // by id

  const Transaction* OpenOn(int connector) const;
  Transaction* OpenOn(int connector);
  bool operator==(const ChargerState&) const = default;
};

std::string ChargerStatePath(const std::string& dir, int station);
// A missing file is a fresh state; a corrupt one is a ConfigError (exit 2) naming file and key.
// An empty charge_point_id takes the file's (a reader that is not the endpoint: pev-station).
ChargerState LoadChargerState(const std::string& dir, int station, const std::string& charge_point_id);
void SaveChargerState(const std::string& dir, const ChargerState& state);

// STATE_DIR/charger_<station>.counters.json, the endpoint's counters (docs/ocpp.md).
std::string CountersPath(const std::string& dir, int station);
// Whether the counters file says the charger is connected and was written at most
// stale_after_s before now_utc (the endpoint rewrites it once a minute while alive). A missing
// file is offline; a corrupt one a ConfigError naming file and key.
bool ChargerOnline(const std::string& dir, int station, int64_t now_utc, int stale_after_s);

}  // namespace pevsched::charger
