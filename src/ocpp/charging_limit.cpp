#include "ocpp/charging_limit.hpp"

#include <cmath>

namespace pevsched::ocpp {

double RoundDownTenth(double value) {
  if (!(value > 0)) return 0.0;
  // value * 10 of a value on the grid can land just below the integer (7.3 * 10 = 72.999...):
  // a relative nudge of 1e-12 and 1e-9 absolute keep it, far below 0.1 of any real limit.
  const double tenths = std::floor(value * 10.0 * (1 + 1e-12) + 1e-9);
  return tenths / 10.0;
}

double LimitInUnit(double kw, const ChargerResolution& c) {
  // Pitfall 8: some EVs take a limit under their minimum current as a stop they never resume
  // from; a pause at 0 they resume from. Below the minimum is therefore 0 (down, never up).
  if (kw * 1000.0 < c.min_current_a * c.voltage_v * c.phases - 1e-9) return 0.0;
  const double native = c.unit == RateUnit::kW ? kw * 1000.0 : kw * 1000.0 / (c.voltage_v * c.phases);
  return RoundDownTenth(native);
}

double LimitToKw(double limit, const ChargerResolution& c) {
  return c.unit == RateUnit::kW ? limit / 1000.0 : limit * c.voltage_v * c.phases / 1000.0;
}

double TakenKw(double kw, const ChargerResolution& c) { return LimitToKw(LimitInUnit(kw, c), c); }

double StepKw(const ChargerResolution& c) { return LimitToKw(0.1, c); }

}  // namespace pevsched::ocpp
