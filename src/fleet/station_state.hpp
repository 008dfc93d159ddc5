#pragma once
// A station's MPC state between horizons: for each committed horizon k, the energy its session
// received in slot k. Keyed by k, so rerunning horizon k replaces its entry instead of adding
// to it: no energy is ever applied twice. Written atomically (temp file, fsync, rename).
#include <cstdint>
#include <map>
#include <string>

namespace pevsched {

struct CommittedSlot {
  int session = -1;          // index into the scenario's sessions, -1 if nothing was plugged in
  double power_kw = 0.0;     // committed x_i(k)
  double energy_kwh = 0.0;   // eta * slot_h * power: what the EV received
};

struct StationState {
  int station = 0;
  std::map<int64_t, CommittedSlot> committed;  // by horizon k

  // Energy the session received in horizons before k.
  double DeliveredBefore(int session, int64_t k) const;
};

// Loads DIR/station_<i>.json; a missing file is an empty state. Throws ConfigError (exit 2) on
// a corrupt file, naming it.
StationState LoadStationState(const std::string& dir, int station);
void SaveStationState(const std::string& dir, const StationState& state);
std::string StationStatePath(const std::string& dir, int station);

}  // namespace pevsched
