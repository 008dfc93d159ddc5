#pragma once
// A station's MPC state between horizons: for each horizon k, what its session received in
// slot k, and its rows of the last committed plans (warm start, and the plan in force when a
// later horizon commits nothing). Keyed by
// k, so rerunning horizon k replaces its entry instead of adding to it: no energy is ever
// applied twice. Written atomically (temp file, fsync, rename).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "config/json_file.hpp"
#include "charging/model/fleet_types.hpp"

namespace pevsched {

struct CommittedSlot {
  int session = -1;          // index into the scenario's sessions, -1 if nothing was plugged in
  double power_kw = 0.0;     // committed x_i(k)
  double energy_kwh = 0.0;   // eta * slot_h * power: what the EV received
  // "plan": slot 0 of horizon k's committed plan; "fallback": horizon k committed nothing, so
  // the plan in force (an earlier horizon's) was applied.
  std::string source = "plan";
};



struct StationState {
  int station = 0;
  std::map<int64_t, CommittedSlot> committed;  // by horizon k
  // The station's rows of the last two committed plans, by horizon: the newest before k is
  // horizon k's warm start and its fallback, also while k itself is being rerun.
  std::map<int64_t, std::vector<double>> plans;

  // The newest plan committed before k (horizon -1 if none).
  PlanRow PlanBefore(int64_t k) const;
  // Records horizon k's committed plan and forgets all but the newest one before it.
  void CommitPlan(int64_t k, std::vector<double> x_kw);
};

// What a station does with horizon k's outcome, in pev-station and in pev-sim --day alike:
// apply slot k of the committed row (or, when the horizon committed nothing, of the plan in
// force) through the charger model to the session plugged in at k, record it under k, and keep
// the committed row as the newest plan. `delivered_kwh` is what that session had before k.
CommittedSlot ApplyHorizonSlot(const std::vector<Session>& sessions, const StationSpec& spec, int64_t k,
                               int session, const std::vector<double>* committed_row,
                               double delivered_kwh, StationState* state);

// The fleet's state before horizon k from every station's file in DIR (one per spec): the
// energy each session received in slots before k, and each station's newest plan before k.
// Throws ConfigError on a corrupt or out-of-range file (LoadStationState).
FleetState LoadFleetState(const std::string& dir, const std::vector<Session>& sessions,
                          const std::vector<StationSpec>& specs, int64_t k);
// The same from states already loaded (LoadStationStates: one per spec, in station order).
FleetState FleetStateOf(const std::vector<StationState>& stations, const std::vector<Session>& sessions, int64_t k);
std::vector<StationState> LoadStationStates(const std::string& dir, const std::vector<Session>& sessions,
                                            const std::vector<StationSpec>& specs);

// Loads DIR/station_<i>.json; a missing file is an empty state. The file is checked against
// the physics it claims to record (docs/limits.md "Input limits and bad input"): slot keys in
// [0, limits::kMaxAbsoluteSlot]; each committed slot's session is the one the scenario has
// plugged in at that station and slot (-1: none); power_kw in [0, min(charger, EV AC limit)]
// (0 while unplugged); energy_kwh in [0, eta * slot_h * power_kw] (to 1e-9); no session received more
// than it asked for (<= its battery); source plan or fallback; plan rows of 1 to
// limits::kMaxHorizonSlots finite powers in [0, spec.p_max_kw]; no unknown key. Anything else
// throws ConfigError (exit 2) naming the file, line, column and key.
StationState LoadStationState(const std::string& dir, int station, const std::vector<Session>& sessions,
                              const StationSpec& spec);
// The same checks on a file already read (JsonFile::Parse names it): what the fuzzer drives.
StationState ParseStationState(const JsonFile& file, int station, const std::vector<Session>& sessions,
                               const StationSpec& spec);
void SaveStationState(const std::string& dir, const StationState& state);
// The same file for each of `states`, written together (io/output_dir.hpp WriteFilesAtomic).
void SaveStationStates(const std::string& dir, const std::vector<StationState>& states);
std::string StationStatePath(const std::string& dir, int station);

}  // namespace pevsched
