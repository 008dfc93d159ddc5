#pragma once
// The day's KPIs (docs/design.md §3.11; docs/day.md "Day summary keys"), computed the same way for the
// fleet, the baselines and the offline optimum. Pure: no files.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "day/day_problem.hpp"
#include "day/day_schedule.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {

struct DayKpis {
  // Energy accounting over the sessions that departed by the end of the day (departure <= k1 + 1).
  // A session that arrived before k0 counts only what was deliverable from k0 on
  // (RequestedInWindowKwh, day/day_deliverable.hpp).
  int sessions_departed = 0;
  double energy_requested_kwh = 0.0;
  double energy_delivered_kwh = 0.0;
  double energy_delivered_share = 0.0;     // delivered / requested (1 when nothing was requested)
  double unmet_energy_kwh = 0.0;           // requested - delivered
  double sessions_fully_served_share = 0.0;  // unmet <= FullyServedToleranceKwh (1 when none departed)
  // The departed sessions left short (not fully served), and how short: the share of its request
  // each one missed, as a distribution (nearest-rank percentiles; 0 when none is short).
  int sessions_short = 0;
  double shortfall_share_median = 0.0;
  double shortfall_share_p95 = 0.0;
  double shortfall_share_max = 0.0;
  // Sessions still plugged in at the end: what they received so far.
  int sessions_open = 0;
  double energy_delivered_open_kwh = 0.0;
  // What counts against the max_deliverable LP (day/day_deliverable.hpp): everything the departed
  // sessions received, and what each open session received up to its day target E'.
  double energy_delivered_in_window_kwh = 0.0;
  // Grid: sum over slots of max(fleet - P, 0) (capacity mode) or |fleet - P| (tracking), kW*slot.
  double grid_error_kw_slots = 0.0;
  double energy_cost_eur = 0.0;  // sum over stations and slots of price * slot_h * power drawn
  double energy_drawn_kwh = 0.0; // sum of slot_h * power drawn (before charger losses)
  double peak_kw = 0.0;          // max over slots of the fleet's power
  double day_cost_eur = 0.0;     // the day problem's objective F at this schedule
  std::vector<double> delivered_by_session;
};

// A session counts as fully served when what it misses is within 1 % of its request or within
// 10 Wh, a charger's metering resolution (a 12 Wh top-up 2 Wh short is no driver left short).
// The request of a session that arrived before k0 is what was deliverable from k0 on.
inline double FullyServedToleranceKwh(double requested_kwh) { return std::max(0.01 * requested_kwh, 0.01); }

// The nearest-rank q-quantile (0 < q <= 1) of `values` (0 when empty): the smallest value with at
// least q of them at or below it.
double NearestRankQuantile(std::vector<double> values, double q);

DayKpis ComputeDayKpis(const FleetInputs& in, const DayProblem& day, const DaySchedule& schedule);

// "capacity_violation_kw_slots" or "tracking_error_kw_slots", by the grid mode.
const char* GridErrorKey(const FleetConfig& config);

}  // namespace pevsched
