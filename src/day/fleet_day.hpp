#pragma once
// The fleet's day as the station state files recorded it (charging/state/station_state.hpp): slot k of
// each station is whatever its pev-station applied for horizon k.
#include <cstdint>
#include <string>

#include "day/day_schedule.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {

struct FleetDay {
  DaySchedule schedule;
  int slots_from_plan = 0;      // station slots applied from their horizon's committed plan
  int slots_from_fallback = 0;  // horizon committed nothing: the plan in force applied
  int slots_missing = 0;        // no entry: the station never applied that horizon (crashed, absent)
};

// Throws ConfigError naming the state file when an entry names a session that is not in the
// scenario or not plugged in at that station and slot.
FleetDay LoadFleetDay(const std::string& state_dir, const FleetInputs& in, int64_t k0, int64_t k1);

}  // namespace pevsched
