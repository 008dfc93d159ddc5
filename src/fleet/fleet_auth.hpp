#pragma once
// Who may say what on a fleet's bus, and the authenticated bus every fleet service talks on
// (docs/security.md "Security"). The rules: only the grid (sender n) announces the horizon and commits
// the plan; only the benchmark (sender -2) publishes the benchmark; stations and the grid
// agent (0..n) publish problems, gradients, fluxes and allocations. Anything else, and any
// other channel, is unauthorised.
#include <memory>
#include <optional>
#include <string>

#include "protocol/fleet_channels.hpp"
#include "transport/auth_bus.hpp"
#include "transport/bus.hpp"

namespace pevsched {

struct FleetProcess;

bool FleetMaySend(const FleetChannels& channels, int stations, const std::string& channel, int32_t sender);

AuthPolicy FleetAuthPolicy(const FleetChannels& channels, int stations, int32_t self,
                           double max_clock_skew_s);

// The fleet secret when security.auth is required: from `key_override` if given, else the
// config's security.key_file, else <state_dir>/fleet.key. Throws ConfigError (exit 2) naming
// the key file if it is missing, readable by others or malformed; nullopt when auth is off.
std::optional<FleetSecret> LoadFleetSecret(const FleetProcess& fp, const std::string& state_dir,
                                           const std::string& key_override);

// `bus` under an AuthBus speaking as `self` when fp has a secret; `bus` itself otherwise.
std::unique_ptr<Bus> SecureFleetBus(std::unique_ptr<Bus> bus, const FleetProcess& fp, int32_t self);

}  // namespace pevsched
