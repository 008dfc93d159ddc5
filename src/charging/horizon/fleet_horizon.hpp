#pragma once
// The contract between the PEV model and everything that runs a horizon (pev-sim, pev-station,
// pev-grid, pev-benchmark): the same config, state and k give the same instance everywhere.
#include <cstdint>
#include <string>
#include <vector>

#include "charging/model/fleet_types.hpp"
#include "core/dynamics/allocation_instance.hpp"

namespace pevsched {

// Everything needed to run one horizon, identical in the simulator and in the fleet. As an
// AllocationInstance: problem has n + 1 agents, T slots, b = P(t), inactive station slots
// masked; graph is the stations plus the grid hub, edges sorted (i, j), hub edges last; x0 is
// the feasible start s = P, x = 0, filled or warm-started.
struct FleetHorizon : AllocationInstance {
  int64_t fleet_id = 1;
  int64_t horizon_id = 0;  // = k, the first slot
  int stations = 0;        // n; agent n is the grid agent
  bool warm_started = false;  // x0 came from a plan committed before k
  uint64_t seed = 1;
  uint64_t config_hash = 0;
  std::vector<int> session_of_station;  // index into sessions of the EV plugged at slot k, or -1
  // Per station, the sessions its cost's targets stand for, in target order (indices into
  // sessions; see charging/horizon/fleet_builder.hpp).
  std::vector<std::vector<int>> target_sessions;
  // grid.signals: openadr3 (docs/openadr.md): per slot where P(t) came from ("event",
  // "default", "safe"), the event that set it and the event that set the grid price ("" none),
  // the signalled cap (before any reservation) and the grid price (NaN: none). Empty with
  // grid.signals: file.
  bool signal_stale = false;
  std::vector<std::string> cap_source, cap_event, price_event;
  std::vector<double> signal_cap_kw, signal_price;
};

}  // namespace pevsched
