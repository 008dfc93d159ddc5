#pragma once
// The scenario file: the sessions a run uses, so runs repeat without re-sampling.
//   # comment lines (the generator notes its seed and options)
//   station,arrival_slot,departure_slot,energy_kwh,battery_kwh,max_power_kw,ev_model
// Slots are absolute 15-min slots of the scenario (slot 0 = fleet.start); departure is exclusive.
#include <string>
#include <vector>

#include "charging/model/fleet_types.hpp"

namespace pevsched {

// The file's text; numbers are written in their shortest exact form, so reading gives back
// the same doubles.
std::string SessionsCsv(const std::vector<Session>& sessions, const std::vector<std::string>& comments);

// A session's physical bounds (docs/limits.md "Input limits and bad input"): arrival in
// [0, limits::kMaxAbsoluteSlot), departure in (arrival, kMaxAbsoluteSlot], battery in
// (0, kMaxBatteryKwh], energy in [0, battery], max_power_kw in (0, kMaxChargerKw]. False sets
// the offending column and what was expected.
bool CheckSession(const Session& session, std::string* key, std::string* expected);

// Throws ConfigError naming the file, the line and the column for a malformed field, a station
// outside [0, stations) (when stations > 0), a row CheckSession refuses, or two sessions of one
// station that overlap. Sessions keep the file's order (the
// index of a session is what FleetState.delivered_kwh refers to).
std::vector<Session> ReadSessionsFile(const std::string& path, int stations);
std::vector<Session> ParseSessionsCsv(const std::string& text, const std::string& name, int stations);

}  // namespace pevsched
