#pragma once
// pev-sim on a fleet config (config/fleet.yaml): horizon fleet.horizon of the PEV model, run
// with the configured dynamics (or every entry of an optional `runs:` list, each defaulting to
// `dynamics:`) through the same RunExperiment path as the paper's instances.
#include <string>

#include "config/config_node.hpp"
#include "config/sim_config.hpp"

namespace pevsched {

// True if the config is a fleet config (it has a `fleet:` section).
bool IsFleetConfig(const ConfigNode& root);

// Reads the fleet config, loads its data and sessions and builds the horizon. `file` is the
// config's path (hashed, and the base of its relative paths). Throws ConfigError, also when the
// horizon cannot be built from it. With `state_dir`, the horizon is built from the fleet's state
// there (energy delivered before k, warm start), exactly as pev-station and pev-grid build it.
SimConfig ReadFleetSimConfig(const ConfigNode& root, const std::string& file, const std::string& state_dir = "");

}  // namespace pevsched
