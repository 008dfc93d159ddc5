#pragma once
// One MPC horizon [k, k+T) of the fleet as a DRA instance (docs/design.md §3). Pure maths: no files.
//
//   Agents 0..n-1 are the stations, agent n the grid agent (active in every slot).
//   Station i is active in slot t iff a session it knows of is plugged in at absolute slot k+t.
//   What it knows is fleet.arrivals: `plugged_in` (default) the EV plugged in at k only, with
//   its declared departure and energy, as an operator knows; `known` every session that
//   overlaps [k, k+T), as reservations; `forecast` as plugged_in, and the load the site's arrival
//   statistics expect from EVs not yet seen keeps fleet.forecast_reserve_share of itself off
//   b(t) and prices the slots it congests (t >= 1; forecast/arrival_forecast.hpp). Sessions
//   that left before k never count.
//   Each known session j is one firm target of the station's cost (core/problem/agent_cost.hpp):
//   window [max(arrival - k, 0), min(departure - k, T)), energy_kwh = max(requested -
//   delivered so far, 0), p_max_kw = min(charger, that EV's AC limit), value = the station's
//   unserved_eur_per_kwh. A session leaving after k+T is asked for its whole need within the
//   horizon; the next horizons see its true departure.
//   Price: the station's tariff at slots k..k+T-1. b(t) = P(k+t), a_i = 1.
//   A station with power reserved in the state (FleetState::reserved_kw: its charger is offline
//   or ignores profiles) knows no session in the horizon, so its x is 0, and b(t) is lowered by
//   every reserve (not below 0): what such chargers draw still fits under P(t).
//   x0: with fleet.warm_start and a plan committed before k, each station's row of it shifted
//   to k (zero where the station takes no part), else x = 0; s = P - sum x (feasible). A warm-
//   started horizon's iteration budget is fleet.warm_max_iterations when that is set.
//   Graph: `network` among the stations (seeded, Erdős–Rényi redrawn until connected) plus
//   AddHub for the grid agent, identical for every k.
//   Noise seed: the configured one mixed with k, so horizons draw independent noise.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "charging/config/fleet_config.hpp"
#include "charging/model/fleet_data.hpp"
#include "charging/horizon/fleet_horizon.hpp"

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

// A signalled horizon's per-slot record (FleetHorizon::cap_source ...) for plan.json:
// {stale, cap_source[], cap_event[], price_event[]}.
nlohmann::json HorizonSignalJson(const FleetHorizon& h);

// Sessions of `station` a horizon [k, k+slots) knows of (see above), in arrival order (indices
// into sessions).
std::vector<int> SessionsInHorizon(const std::vector<Session>& sessions, int station, int64_t k,
                                   int slots, ArrivalInfo arrivals);

}  // namespace pevsched
