#include "day/day_kpis.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include "day/day_deliverable.hpp"

#include "pev/scenario/scenario_clock.hpp"
#include "pev/scenario/tariff.hpp"

namespace pevsched {

const char* GridErrorKey(const FleetConfig& config) {
  return config.grid.mode == GridMode::kCapacity ? "capacity_violation_kw_slots" : "tracking_error_kw_slots";
}

DayKpis ComputeDayKpis(const FleetInputs& in, const DayProblem& day, const DaySchedule& schedule) {
  DayKpis k;
  k.delivered_by_session = schedule.DeliveredBySession(in.sessions.size());
  const int64_t end = schedule.last_slot() + 1;
  int fully = 0;
  for (size_t a = 0; a < day.session_of_agent.size(); ++a) {
    const int j = day.session_of_agent[a];
    const Session& s = in.sessions[j];
    const double got = k.delivered_by_session[j];
    if (s.departure_slot <= end) {
      const double requested = RequestedInWindowKwh(s, in.config.station_specs[s.station], day.first_slot);
      ++k.sessions_departed;
      k.energy_requested_kwh += requested;
      k.energy_delivered_kwh += got;
      k.energy_delivered_in_window_kwh += got;
      if (requested - got <= FullyServedToleranceKwh(requested)) ++fully;
    } else {
      ++k.sessions_open;
      k.energy_delivered_open_kwh += got;
      const double target = std::get<PevStationCost>(day.problem.costs[a]).targets.front().energy_kwh;
      k.energy_delivered_in_window_kwh += std::min(got, target);
    }
  }
  k.unmet_energy_kwh = k.energy_requested_kwh - k.energy_delivered_kwh;
  k.energy_delivered_share = k.energy_requested_kwh > 0 ? k.energy_delivered_kwh / k.energy_requested_kwh : 1.0;
  k.sessions_fully_served_share = k.sessions_departed > 0 ? static_cast<double>(fully) / k.sessions_departed : 1.0;

  const bool capacity = in.config.grid.mode == GridMode::kCapacity;
  for (int t = 0; t < schedule.slots; ++t) {
    const double fleet = schedule.FleetPowerKw(t);
    const double excess = fleet - day.problem.b[t];
    k.grid_error_kw_slots += capacity ? std::max(excess, 0.0) : std::fabs(excess);
    k.peak_kw = std::max(k.peak_kw, fleet);
    for (int i = 0; i < schedule.stations; ++i) {
      if (schedule.power_kw(i, t) == 0.0) continue;
      const double price = PricePerKwh(in.data, in.config.station_specs[i].tariff, in.config.clock,
                                       schedule.first_slot + t);
      k.energy_cost_eur += price * kSlotHours * schedule.power_kw(i, t);
      k.energy_drawn_kwh += kSlotHours * schedule.power_kw(i, t);
    }
  }
  k.day_cost_eur = TotalCost(day.problem, DayScheduleAsAgents(day, schedule));
  return k;
}

}  // namespace pevsched
