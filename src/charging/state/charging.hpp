#pragma once
// What one committed slot does to one EV (docs/design.md §3.9). The plan is a negotiated number; the
// charger is physics: it never draws while nothing is plugged in, never above the charger's or
// the EV's AC limit, never backwards, and the EV stops drawing once it has taken the energy it
// asked for (its battery is full). Pure: the MPC in the fleet, the baselines and the KPIs all
// apply slots through this one function, so they account energy identically.
#include <cstdint>

#include "charging/model/fleet_types.hpp"

namespace pevsched {

struct AppliedCharge {
  double power_kw = 0.0;   // drawn from the grid during the slot
  double energy_kwh = 0.0; // stored in the battery: eta * slot_h * power_kw
};

// The most the session can draw: min(charger rating, the EV's AC limit).
double SessionPowerLimitKw(const Session& session, const StationSpec& spec);

// `session` may be null (nothing plugged in). `delivered_kwh` is what the session received
// before `slot`. planned_kw = +inf charges as fast as the charger and the EV allow; NaN is 0.
// A station with a known charger (spec.charger) draws what that charger takes of planned_kw:
// min(ocpp::TakenKw(planned), charger and EV limit, what the EV still takes).
AppliedCharge ApplyCharge(const Session* session, const StationSpec& spec, int64_t slot,
                          double planned_kw, double delivered_kwh);

// v_j, the value of a session's unserved energy in a problem of `slots` slots whose target
// window ends at `to_slot`: v*(1 + rho*(W - to_slot)_+/W), W the spec's window or else `slots`.
double SessionValuePerKwh(const StationSpec& spec, int to_slot, int slots);

// The session of `station` plugged in at `slot` (index into sessions), or -1.
int SessionPluggedAt(const std::vector<Session>& sessions, int station, int64_t slot);

}  // namespace pevsched
