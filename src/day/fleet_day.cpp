#include "day/fleet_day.hpp"

#include <fmt/format.h>

#include "config/config_error.hpp"
#include "charging/state/station_state.hpp"
#include "charging/state/charging.hpp"

namespace pevsched {

FleetDay LoadFleetDay(const std::string& state_dir, const FleetInputs& in, int64_t k0, int64_t k1) {
  const int n = in.config.stations;
  FleetDay day;
  day.schedule = DaySchedule(k0, static_cast<int>(k1 - k0 + 1), n);
  for (int i = 0; i < n; ++i) {
    const StationState state = LoadStationState(state_dir, i, in.sessions, in.config.station_specs[i]);
    for (int64_t k = k0; k <= k1; ++k) {
      const auto it = state.committed.find(k);
      if (it == state.committed.end()) {
        ++day.slots_missing;
        continue;
      }
      const CommittedSlot& c = it->second;
      (c.source == "fallback" ? day.slots_from_fallback : day.slots_from_plan) += 1;
      if (c.session < 0) continue;  // LoadStationState checked it is the session plugged in at k
      const int t = static_cast<int>(k - k0);
      day.schedule.session(i, t) = c.session;
      day.schedule.power_kw(i, t) = c.power_kw;
      day.schedule.energy_kwh(i, t) = c.energy_kwh;
    }
  }
  return day;
}

}  // namespace pevsched
