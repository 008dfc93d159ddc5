#pragma once
// Samples charging sessions from the ElaadNL distributions (docs/design.md §3.10). Pure: every
// draw is the counter hash of (seed, station, day, candidate, field), so the same seed gives the
// same sessions whatever else changes, and a station's sessions do not depend on the others.
//
// Per station and calendar day, `arrivals_per_day` candidate arrivals are drawn from the
// weekday or weekend arrival curve of the charger kind (15-min bins). In time order, a candidate
// that comes while the charger is still occupied is dropped (the driver goes elsewhere); the
// others get
//   - a stay from time_of_stay_given_arrival_hour (10-min bucket, uniform inside it), or from the
//     connection-time table, rounded to whole slots, at least one;
//   - an EV model drawn by registrations (battery, max AC power);
//   - an energy from the energy-demand table, capped by the battery and by what the stay allows
//     at min(charger, EV) power and the station's efficiency, floored to whole Wh.
// The weekend file has no workplace column: workplaces see no arrivals on weekends.
#include <cstdint>
#include <string>
#include <vector>

#include "charging/model/fleet_data.hpp"
#include "charging/model/fleet_types.hpp"
#include "charging/model/scenario_clock.hpp"

namespace pevsched {

enum class StayModel { kTimeOfStayGivenArrivalHour, kConnectionTime };
const char* ToString(StayModel model);
bool ParseStayModel(const std::string& name, StayModel* out);

struct SessionSamplingOptions {
  int days = 1;                        // calendar days from the scenario's start date
  std::string charger_kind = "private";  // the ElaadNL column: private, public or workplace
  int arrivals_per_day = 2;            // candidate arrivals per station and day
  StayModel stay_model = StayModel::kTimeOfStayGivenArrivalHour;
  uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};

// The charger kind must have a weekday arrival curve and an energy (and, for that stay model,
// a connection-time) column.
bool CheckSamplingData(const SessionSamplingOptions& options, const FleetData& data,
                       std::string* error);

// Sessions sorted by station, then arrival; arrivals before absolute slot 0 are dropped.
// Requires CheckSamplingData and one StationSpec per station.
std::vector<Session> SampleSessions(const SessionSamplingOptions& options, const FleetData& data,
                                    const std::vector<StationSpec>& stations,
                                    const ScenarioClock& clock);

// Index drawn with probability weights[k] / sum(weights), u in (0, 1).
int SampleIndex(const std::vector<double>& weights, double u);
// From an exceedance table (row p = value that p % of sessions reach): the value at p = 100 u,
// linearly interpolated between rows.
double SampleExceedance(const std::vector<double>& value_at_percent, double u);

}  // namespace pevsched
