#include "day/day_kpis.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include "day/day_deliverable.hpp"

#include "charging/model/scenario_clock.hpp"
#include "charging/scenario/tariff.hpp"

namespace pevsched {

const char* GridErrorKey(const FleetConfig& config) {
  return config.grid.mode == GridMode::kCapacity ? "capacity_violation_kw_slots" : "tracking_error_kw_slots";
}

double NearestRankQuantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<size_t>(std::ceil(q * static_cast<double>(values.size())));
  return values[std::clamp<size_t>(rank, 1, values.size()) - 1];
}

DayKpis ComputeDayKpis(const FleetInputs& in, const DayProblem& day, const DaySchedule& schedule) {
  DayKpis k;
  k.delivered_by_session = schedule.DeliveredBySession(in.sessions.size());
  const int64_t end = schedule.last_slot() + 1;
  int fully = 0;
  std::vector<double> shortfalls;  // share of the request missed, per departed session left short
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
      else shortfalls.push_back((requested - got) / requested);
    } else {
      ++k.sessions_open;
      k.energy_delivered_open_kwh += got;
      const double target = std::get<PevStationCost>(day.problem.costs[a]).targets.front().energy_kwh;
      k.energy_delivered_in_window_kwh += std::min(got, target);
    }
  }
  k.unmet_energy_kwh = k.energy_requested_kwh - k.energy_delivered_kwh;
  k.sessions_short = static_cast<int>(shortfalls.size());
  k.shortfall_share_median = NearestRankQuantile(shortfalls, 0.5);
  k.shortfall_share_p95 = NearestRankQuantile(shortfalls, 0.95);
  k.shortfall_share_max = NearestRankQuantile(shortfalls, 1.0);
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
