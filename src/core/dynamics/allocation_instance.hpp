#pragma once
// One run of the dynamics, whole: the problem, the network and its schedule, the noise, the
// dynamics, the termination rule and the feasible start. pev-sim builds one from a config, the
// fleet builds one per MPC horizon (FleetHorizon extends it), and AllocationSolver runs one.
#include "core/dynamics/dynamics_options.hpp"
#include "core/graph/edge_schedule.hpp"
#include "core/graph/graph.hpp"
#include "core/noise/noise_model.hpp"
#include "core/problem/energy_multipliers.hpp"
#include "core/problem/problem.hpp"
#include "core/termination/termination.hpp"

namespace pevsched {

struct AllocationInstance {
  Problem problem;
  Graph graph;
  EdgeSchedule schedule;
  NoiseOptions noise;
  DynamicsOptions dynamics;
  TerminationOptions termination;
  AgentMatrix x0;  // feasible: Σ a_i x_i = b
  // The multipliers the dynamics start from (core/problem/energy_multipliers.hpp), per agent
  // MultiplierCount entries; empty: all 0. A warm-started horizon carries the last horizon's
  // (fleet.warm_multipliers), so its start is near a fixed point of x and multipliers together.
  EnergyMultipliers multipliers0;
};

}  // namespace pevsched
