#pragma once
// The contract between the PEV model and everything that runs a horizon (pev-sim, pev-station,
// pev-grid, pev-benchmark): the same config, state and k give the same instance everywhere.
#include <cstdint>
#include <string>
#include <vector>

#include "core/dynamics/allocation_instance.hpp"

namespace pevsched {

// One charging session (an EV plugged into one station), in absolute slots of the day/scenario.
struct Session {
  int station = 0;
  int64_t arrival_slot = 0;    // plugged in from this slot
  int64_t departure_slot = 0;  // gone at this slot (exclusive)
  double energy_kwh = 0.0;     // requested energy
  double battery_kwh = 0.0;
  double max_power_kw = 0.0;   // the EV's AC limit
  std::string ev_model;
};

struct StationSpec {
  double p_max_kw = 11.0;  // charger rating (the session's EV limit also applies)
  double eta = 0.95;
  double gamma = 0.002;    // battery wear weight, > 0
  std::string tariff;      // name of a tariff in FleetData
  double energy_weight = 1.0;  // w: spreads a forced shortfall (per kWh^2), > 0
  double unserved_eur_per_kwh = 1.0;  // v: value of unserved energy, per stored kWh, > 0
  // rho >= 0: a session leaving sooner is worth more, v_j = v*(1 + rho*(T - to_j)/T), so when
  // the feeder cannot serve everyone the sessions that leave first are filled first.
  double departure_priority = 0.0;
};

// A station's row of a committed plan: x_i over [horizon, horizon + T).
struct PlanRow {
  int64_t horizon = -1;  // -1: none
  std::vector<double> x_kw;

  // The plan's power for absolute slot k; 0 outside it.
  double PowerAt(int64_t k) const {
    if (horizon < 0 || k < horizon || k - horizon >= static_cast<int64_t>(x_kw.size())) return 0.0;
    return x_kw[static_cast<size_t>(k - horizon)];
  }
};

// What the MPC has done before slot k: energy delivered per session (index into sessions), and
// each station's row of the last plan committed before k (the warm start; empty: none).
struct FleetState {
  int64_t next_slot = 0;  // the first slot not yet committed
  std::vector<double> delivered_kwh;
  std::vector<PlanRow> plan_before;  // per station, or empty
};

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
  // sessions; see pev/fleet_builder.hpp).
  std::vector<std::vector<int>> target_sessions;
  // grid.signals: openadr3 (docs/openadr.md): per slot where P(t) came from ("event",
  // "default", "safe"), the event that set it and the event that set the grid price ("" none).
  // Empty with grid.signals: file.
  bool signal_stale = false;
  std::vector<std::string> cap_source, cap_event, price_event;
};

}  // namespace pevsched
