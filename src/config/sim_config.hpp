#pragma once
// What pev-sim runs: one instance, one network, one noise model, and a list of dynamics runs.
#include <optional>
#include <string>
#include <vector>

#include "config/config_node.hpp"
#include "core/dynamics/allocation_instance.hpp"
#include "core/dynamics/dynamics_options.hpp"
#include "core/graph/edge_schedule.hpp"
#include "core/graph/generators.hpp"
#include "core/noise/noise_model.hpp"
#include "core/problem/paper_instance.hpp"
#include "core/termination/termination.hpp"

namespace pevsched {

struct RunSpec {
  DynamicsOptions dynamics;
  std::string label;  // defaults to "<dynamics>/<mode>"
};

struct OutputOptions {
  int record_every = 1;       // trajectory row every this many iterations
  int states_max_agents = 200;  // states.csv is written for instances up to this size
};

struct SimConfig {
  uint64_t seed = 1;
  QuadraticBoxInstanceOptions instance;
  // Set by ReadFleetSimConfig (sim/fleet_sim_config.hpp): run this built PEV horizon (its
  // problem, graph, schedule and x0) instead of the quadratic_box instance, whose `instance`
  // and `graph` are then unused; `fleet` names it in the summary.
  std::optional<AllocationInstance> built;
  struct FleetTag {
    int64_t fleet_id = 1, horizon_id = 0;
    int stations = 0;
    uint64_t config_hash = 0;
  };
  std::optional<FleetTag> fleet;
  GraphOptions graph;
  EdgeScheduleOptions schedule;
  NoiseOptions noise;
  TerminationOptions termination;
  std::vector<RunSpec> runs;
  OutputOptions output;
  double ipopt_tolerance = 1e-10;
};

// Reads and validates a pev-sim config; throws ConfigError (file, line, key, expectation).
SimConfig ReadSimConfig(const ConfigNode& root);

// Reads the dynamics keys of one run entry (shared with the fleet config).
DynamicsOptions ReadDynamics(const ConfigNode& node, const DynamicsOptions& defaults);
NoiseOptions ReadNoise(const ConfigNode& node, uint64_t seed);
TerminationOptions ReadTermination(const ConfigNode& node);
void ReadNetwork(const ConfigNode& node, uint64_t seed, GraphOptions* graph,
                 EdgeScheduleOptions* schedule);

}  // namespace pevsched
