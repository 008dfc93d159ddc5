#pragma once
// Who may say what on a fleet's bus, and the authenticated bus every fleet service talks on
// (docs/security.md "Security"). The rules: only the grid (sender n) announces the horizon and
// commits the plan, and it signs both; only the benchmark (sender -2, with the grid's file)
// publishes the benchmark, signed too; stations and the grid agent (0..n) publish problems,
// gradients, fluxes and allocations, with one tag per receiver under the pairwise keys of
// their own file. Anything else, and any other channel, is unauthorised.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/graph/graph.hpp"
#include "protocol/fleet_channels.hpp"
#include "transport/auth_bus.hpp"
#include "transport/bus.hpp"
#include "transport/fleet_key.hpp"

namespace pevsched {

struct FleetProcess;

bool FleetMaySend(const FleetChannels& channels, int stations, const std::string& channel, int32_t sender);
// The channels only the grid's key signs: the announcement, the commit, the benchmark.
bool FleetSigned(const FleetChannels& channels, const std::string& channel);
// Whom `self`'s messages on `channel` are for: a station's gradients and fluxes, its neighbours
// in `graph` and the grid agent (who else hears them discards them); everything else, every
// party (the grid's own messages to itself are the benchmark's, which holds the grid's file).
std::vector<int32_t> FleetAudience(const FleetChannels& channels, const Graph& graph, int32_t self,
                                   const std::string& channel);

AuthPolicy FleetAuthPolicy(const FleetChannels& channels, const Graph& graph, int stations, int32_t self,
                           double max_clock_skew_s);

// Party `party`'s key file when security.auth is required: `key_override` if given, else its
// file (grid.key, station_I.key) in the config's security.key_dir, else in <state_dir>/keys.
// Throws ConfigError (exit 2) naming the file if it is missing, readable by others, malformed,
// another party's, or of a fleet of another size; nullopt when auth is off.
std::optional<PartyKeys> LoadPartyKeys(const FleetProcess& fp, int32_t party, const std::string& state_dir,
                                       const std::string& key_override);

// `bus` under an AuthBus speaking as `self` when fp has keys; `bus` itself otherwise.
std::unique_ptr<Bus> SecureFleetBus(std::unique_ptr<Bus> bus, const FleetProcess& fp, int32_t self);

}  // namespace pevsched
