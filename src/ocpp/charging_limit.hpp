// What a charger takes of a power limit (docs/ocpp.md "Profiles"): the limit goes out in the
// charger's unit (W, or A per phase at its voltage and phases), rounded down to 0.1 of that
// unit (pitfall 4), and as 0 when it is under the EV's minimum current (pitfall 8). The one
// rule: pev-charger writes its profiles with it, and the charging model's actuator
// (charging/state/charging.hpp ApplyCharge, which pev-sim, pev-station and pev-day call)
// applies it to a station whose charger is known, so the simulator and the fleet record what
// the charger will really draw. Pure arithmetic: no I/O.
#pragma once

namespace pevsched::ocpp {

enum class RateUnit { kW, kA };  // OCPP's chargingRateUnit "W" or "A"

struct ChargerResolution {
  RateUnit unit = RateUnit::kW;
  int phases = 3;
  double voltage_v = 230.0;    // phase to neutral
  double min_current_a = 0.0;  // per phase: a limit in (0, this) goes out as 0; 0 = off
  bool operator==(const ChargerResolution&) const = default;
};

// floor to a multiple of 0.1, robust to the binary representation of values already on the
// grid (7.3 stays 7.3, never 7.2). Negative values become 0; +inf stays +inf.
double RoundDownTenth(double value);
// kW to the charger's unit (W = 1000 kW; A per phase = 1000 kW / (V * phases)), rounded down
// to 0.1; 0 when under min_current_a.
double LimitInUnit(double kw, const ChargerResolution& charger);
// A limit in the charger's unit back in kW: the most the charger draws under it.
double LimitToKw(double limit, const ChargerResolution& charger);
// What the charger will draw at most when told `kw`: LimitToKw(LimitInUnit(kw)), at most kw
// (up to RoundDownTenth's nudge, below 1e-9 of a step).
double TakenKw(double kw, const ChargerResolution& charger);
// One step of the charger's unit (0.1 W or 0.1 A per phase) in kW.
double StepKw(const ChargerResolution& charger);

}  // namespace pevsched::ocpp
