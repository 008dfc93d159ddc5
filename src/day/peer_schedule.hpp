#pragma once
// A peer's day: the schedule another scheduler computed for the same day (tools/peers/acn_peer.py
// runs acnportal's), scored by pev-day like every baseline (docs/day.md "Peers"). The peer's file is
// what each station draws, in kW, per absolute slot:
//   slot,station_0_kw,...,station_<n-1>_kw      one row per slot k0..k1, in any order
// It is applied through the same charger physics (ApplyDay), so a peer is never credited with
// energy an EV could not take. The peer's setup (--peer-inputs) comes from the same inputs.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "day/day_problem.hpp"
#include "day/day_schedule.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {

struct PeerSchedule {
  std::string name;      // [A-Za-z0-9_]+: the KPIs are summary.json's peers.NAME
  DaySchedule schedule;  // the file's kW applied through ApplyDay
};

// Planned kW per slot (k0..k1) and station from a peer's file. Throws ConfigError naming the
// file, the line and the column: a header other than the one above, a slot outside [k0, k1] or
// given twice or missing, a value that is not a finite number >= 0.
std::vector<std::vector<double>> ReadPeerCsv(const std::string& path, int stations, int64_t k0, int64_t k1);

// --peer NAME=FILE: reads FILE and applies it. Throws ConfigError on a bad NAME or file.
PeerSchedule LoadPeerSchedule(const std::string& name_eq_file, const FleetInputs& in, int64_t k0, int64_t k1);

// Throws ConfigError when two peers share a name.
void RequireDistinctPeerNames(const std::vector<PeerSchedule>& peers);

// summary.json's "peers": each peer's KPIs under its name, the same keys as the baselines'.
nlohmann::json PeersKpisJson(const FleetInputs& in, const DayProblem& day, const std::vector<PeerSchedule>& peers,
                             double offline_cost, double max_deliverable_kwh);

// What a peer needs to schedule the day on the same inputs (pev-day --peer-inputs): the window,
// the slot length, each station's p_max_kw and eta, P(t) per slot of the window and the
// sessions plugged in during it (index into the sessions file, station, slots, energy_kwh,
// max_power_kw: the EV's AC limit).
nlohmann::json PeerInputsJson(const FleetInputs& in, const DayProblem& day);

}  // namespace pevsched
