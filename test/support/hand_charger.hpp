#pragma once
// The charger of docs/day.md "A day of charging (receding horizon over LCM)", written out by hand for the tests that check what a station
// applied (in-process fleet, run_day, chaos day): an independent oracle of
// src/charging/state/charging.cpp, never a call to it. Nothing plugged in draws 0; otherwise the
// plan, never backwards, never above min(charger, EV), never more than the EV still needs.
#include <algorithm>

namespace pevsched::testing {

inline constexpr double kHandSlotHours = 0.25;  // 15-minute slots

// `plugged`: an EV is plugged in at the slot; need_kwh: what its session asked for in all;
// delivered_kwh: what it got before the slot.
inline double HandChargerKw(bool plugged, double planned_kw, double charger_kw, double ev_kw, double need_kwh,
                            double delivered_kwh, double eta) {
  if (!plugged || !(planned_kw > 0.0)) return 0.0;  // also NaN
  const double room_kw = std::max(need_kwh - delivered_kwh, 0.0) / (eta * kHandSlotHours);
  return std::min({planned_kw, std::min(charger_kw, ev_kw), room_kw});
}

}  // namespace pevsched::testing
