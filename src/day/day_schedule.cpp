#include "day/day_schedule.hpp"

#include "charging/state/charging.hpp"

namespace pevsched {

DaySchedule::DaySchedule(int64_t k0, int num_slots, int num_stations)
    : first_slot(k0), slots(num_slots), stations(num_stations),
      power_kw(Eigen::MatrixXd::Zero(num_stations, num_slots)),
      energy_kwh(Eigen::MatrixXd::Zero(num_stations, num_slots)),
      session(Eigen::MatrixXi::Constant(num_stations, num_slots, -1)) {}

std::vector<double> DaySchedule::DeliveredBySession(size_t sessions) const {
  std::vector<double> out(sessions, 0.0);
  for (int i = 0; i < stations; ++i)
    for (int t = 0; t < slots; ++t)
      if (session(i, t) >= 0 && static_cast<size_t>(session(i, t)) < sessions) out[session(i, t)] += energy_kwh(i, t);
  return out;
}

DaySchedule ApplyDay(const FleetInputs& in, int64_t k0, int64_t k1, const SlotPlanner& planner) {
  const int n = in.config.stations;
  DaySchedule day(k0, static_cast<int>(k1 - k0 + 1), n);
  std::vector<double> delivered(in.sessions.size(), 0.0);
  for (int64_t k = k0; k <= k1; ++k) {
    const std::vector<double> planned = planner(k, delivered);
    const int t = static_cast<int>(k - k0);
    for (int i = 0; i < n; ++i) {
      const int s = SessionPluggedAt(in.sessions, i, k);
      if (s < 0) continue;
      const AppliedCharge a = ApplyCharge(&in.sessions[s], in.config.station_specs[i], k, planned[i], delivered[s]);
      day.session(i, t) = s;
      day.power_kw(i, t) = a.power_kw;
      day.energy_kwh(i, t) = a.energy_kwh;
    }
    for (int i = 0; i < n; ++i)
      if (day.session(i, t) >= 0) delivered[day.session(i, t)] += day.energy_kwh(i, t);
  }
  return day;
}

}  // namespace pevsched
