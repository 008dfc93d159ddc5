#include "gap/fleet_epsilon.hpp"

#include <exception>

#include "charging/horizon/fleet_builder.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {

bool EpsilonInputsFromConfig(const std::string& file, const std::vector<std::string>& overrides,
                             EpsilonInputs* out, std::string* error) {
  try {
    const FleetInputs in = LoadFleetInputs(LoadFleetConfig(file, overrides));
    FleetState state;
    state.delivered_kwh.assign(in.sessions.size(), 0.0);
    FleetHorizon h;
    if (!BuildFleetHorizon(in.config, in.data, in.sessions, state, in.config.horizon, &h, error))
      return false;
    out->dt = in.config.dynamics.dt;
    out->max_degree = h.graph.MaxWeightedDegree();
    out->agents = in.config.stations + 1;
    out->slots = h.problem.slots;
    return true;
  } catch (const std::exception& e) {
    *error = e.what();
    return false;
  }
}

}  // namespace pevsched
