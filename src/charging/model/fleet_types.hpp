#pragma once
// The PEV model's plain data: a charging session, a station, a plan row and the MPC state.
// The bottom floor of src/charging: every other room reads these, and they read nothing of it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ocpp/charging_limit.hpp"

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
  // rho >= 0: a session leaving sooner is worth more, v_j = v*(1 + rho*(W - to_j)_+/W), so when
  // the feeder cannot serve everyone the sessions that leave first are filled first.
  double departure_priority = 0.0;
  // W, in slots: the ranking's reach. 0: the whole horizon T (a gentle slope over the day).
  // A short window ranks steeply only the sessions leaving soon, which are the ones a binding
  // feeder forces a choice between, and leaves cost to decide among the later ones.
  int departure_priority_slots = 0;
  // The station's charger as an actuator (station.charger_*): it takes a planned power rounded
  // down to 0.1 of its unit, and 0 under the EV's minimum current (ocpp/charging_limit.hpp, the
  // rule pev-charger writes its profiles with). None: the model's exact actuator.
  std::optional<ocpp::ChargerResolution> charger;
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
  // Per station (or empty: none), power it may draw outside any plan: a charger offline or
  // ignoring its profiles (docs/ocpp.md "Faults keep the feeder safe"). The horizon keeps it
  // off P(t) in every slot and plans nothing for that station, so the feeder holds whatever
  // the charger draws.
  std::vector<double> reserved_kw;
};

}  // namespace pevsched
