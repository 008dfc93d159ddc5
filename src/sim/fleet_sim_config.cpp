#include "sim/fleet_sim_config.hpp"

#include "charging/horizon/fleet_builder.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/state/station_state.hpp"

namespace pevsched {

bool IsFleetConfig(const ConfigNode& root) { return root.Has("fleet"); }

SimConfig ReadFleetSimConfig(const ConfigNode& root, const std::string& file, const std::string& state_dir) {
  const FleetConfig fleet = ReadFleetConfig(root, file);
  const FleetInputs inputs = LoadFleetInputs(fleet);
  FleetHorizon horizon;
  std::string error;
  // Without a state directory nothing has been delivered before slot k and nothing was planned.
  const FleetState state = state_dir.empty()
                               ? FleetState{}
                               : LoadFleetState(state_dir, inputs.sessions, fleet.station_specs, fleet.horizon);
  if (!BuildFleetHorizon(fleet, inputs.data, inputs.sessions, state, fleet.horizon, &horizon, &error))
    throw ConfigError(file, 0, "fleet", "a horizon that can be built: " + error);

  SimConfig c;
  c.seed = fleet.seed;
  c.graph = fleet.graph;
  c.schedule = fleet.schedule;
  c.noise = horizon.noise;  // seeded per horizon
  c.termination = horizon.termination;  // a warm-started horizon may have a shorter budget
  c.runs = fleet.runs;
  if (c.runs.empty()) c.runs.push_back({fleet.dynamics, fleet.dynamics_label});
  c.output = fleet.output;
  c.ipopt_tolerance = fleet.ipopt_tolerance;
  c.fleet = SimConfig::FleetTag{horizon.fleet_id, horizon.horizon_id, horizon.stations, horizon.config_hash};
  c.built = static_cast<AllocationInstance&&>(std::move(horizon));
  return c;
}

}  // namespace pevsched
