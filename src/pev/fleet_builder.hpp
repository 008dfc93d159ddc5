#pragma once
// One MPC horizon [k, k+T) of the fleet as a DRA instance (DESIGN.md §3). Pure maths: no files.
//
//   Agents 0..n-1 are the stations, agent n the grid agent (active in every slot).
//   Station i is active in slot t iff one of its sessions is plugged in at absolute slot k+t.
//   Sessions that left before k or arrive at k+T or later do not count.
//   Several sessions of one station in the horizon: PevStationCost has one energy term, so it
//   is the first one's (the EV plugged at k, else the first to arrive), with
//     energy_kwh = max(requested - delivered so far, 0), departure_slot = departure - k
//   (may exceed T: the cost counts slots t < min(d, T)). Later sessions' slots are active with
//   price, wear and box terms only; their demand enters when a later horizon makes them first
//   (receding horizon). p_max_kw = min(charger, every counted EV's AC limit), so no plan drives
//   an EV above its limit.
//   Price: the station's tariff at slots k..k+T-1. b(t) = P(k+t), a_i = 1.
//   x0: with fleet.warm_start and a plan committed before k, each station's row of it shifted
//   to k (zero where the station takes no part), else x = 0; s = P - sum x (feasible). A warm-
//   started horizon's iteration budget is fleet.warm_max_iterations when that is set.
//   Graph: `network` among the stations (seeded, Erdős–Rényi redrawn until connected) plus
//   AddHub for the grid agent, identical for every k.
//   Noise seed: the configured one mixed with k, so horizons draw independent noise.
#include <cstdint>
#include <string>
#include <vector>

#include "pev/fleet_config.hpp"
#include "pev/fleet_data.hpp"
#include "pev/fleet_horizon.hpp"

namespace pevsched {

// Returns false with *error when the inputs do not fit (an unknown tariff, a FleetState of the
// wrong size, a session of a station that does not exist, a graph that cannot be drawn).
bool BuildFleetHorizon(const FleetConfig& config, const FleetData& data,
                       const std::vector<Session>& sessions, const FleetState& state, int64_t k,
                       FleetHorizon* horizon, std::string* error);

// The same for inputs known to fit (LoadFleetInputs checked them); throws std::invalid_argument
// otherwise.
FleetHorizon BuildFleetHorizon(const FleetConfig& config, const FleetData& data,
                               const std::vector<Session>& sessions, const FleetState& state,
                               int64_t k);

// Sessions of `station` that overlap [k, k+slots), in arrival order (indices into sessions).
std::vector<int> SessionsInHorizon(const std::vector<Session>& sessions, int station, int64_t k,
                                   int slots);

}  // namespace pevsched
