#include "day/day_problem.hpp"

#include <algorithm>

#include "charging/state/charging.hpp"
#include "charging/scenario/grid_power.hpp"
#include "charging/scenario/tariff.hpp"

namespace pevsched {

DayProblem BuildDayProblem(const FleetInputs& in, int64_t k0, int64_t k1) {
  const FleetConfig& c = in.config;
  const int T = static_cast<int>(k1 - k0 + 1);
  DayProblem day;
  day.first_slot = k0;
  for (size_t j = 0; j < in.sessions.size(); ++j)
    if (in.sessions[j].departure_slot > k0 && in.sessions[j].arrival_slot <= k1)
      day.session_of_agent.push_back(static_cast<int>(j));
  const int m = static_cast<int>(day.session_of_agent.size());
  Problem& p = day.problem;
  p.slots = T;
  p.a = Eigen::VectorXd::Ones(m + 1);
  p.b.resize(T);
  const std::vector<double> supply = SupplyKw(c.supply, in.data, c.clock, k0, T);
  for (int t = 0; t < T; ++t) p.b[t] = supply[t];
  p.active.assign(static_cast<size_t>(m + 1) * T, 0);
  for (int a = 0; a < m; ++a) {
    const Session& s = in.sessions[day.session_of_agent[a]];
    StationSpec spec = c.station_specs[s.station];
    // One problem over the whole day has no "now" to measure a ranking window from (a window
    // from its first slot would rank only the sessions leaving then), so it ranks by departure
    // over the whole day, as the horizon's default shape does (docs/design.md §3.5).
    spec.departure_priority_slots = 0;
    PevStationCost cost;
    cost.price_per_kwh.resize(T);
    for (int t = 0; t < T; ++t) cost.price_per_kwh[t] = PricePerKwh(in.data, spec.tariff, c.clock, k0 + t);
    cost.slot_h = kSlotHours;
    cost.gamma = spec.gamma;
    cost.eta = spec.eta;
    cost.energy_weight = spec.energy_weight;
    cost.penalty = c.station_penalty;
    EnergyTarget target;
    target.p_max_kw = SessionPowerLimitKw(s, spec);
    const int64_t end = k1 + 1;
    const double after = spec.eta * target.p_max_kw * kSlotHours * static_cast<double>(std::max<int64_t>(s.departure_slot - end, 0));
    target.energy_kwh = std::max(s.energy_kwh - after, 0.0);
    target.surplus_kwh = s.energy_kwh - target.energy_kwh;  // still plugged in: may take its whole request
    target.from_slot = static_cast<int>(std::max(s.arrival_slot, k0) - k0);
    target.to_slot = static_cast<int>(std::min(s.departure_slot, end) - k0);
    target.value_per_kwh = SessionValuePerKwh(spec, target.to_slot, T);  // needs to_slot
    cost.targets.push_back(target);
    p.costs.emplace_back(cost);
    for (int64_t k = std::max(s.arrival_slot, k0); k < std::min(s.departure_slot, end); ++k)
      p.active[static_cast<size_t>(a) * T + static_cast<size_t>(k - k0)] = 1;
  }
  GridAgentCost grid = c.grid;
  grid.SetCapFloor(p.b);
  p.costs.emplace_back(grid);
  std::fill(p.active.begin() + static_cast<ptrdiff_t>(m) * T, p.active.end(), 1);
  return day;
}

AgentMatrix DayScheduleAsAgents(const DayProblem& day, const DaySchedule& schedule) {
  const int m = static_cast<int>(day.session_of_agent.size());
  const int T = day.problem.slots;
  AgentMatrix x = AgentMatrix::Zero(m + 1, T);
  std::vector<int> agent_of_session;
  for (int a = 0; a < m; ++a) {
    const int s = day.session_of_agent[a];
    if (static_cast<int>(agent_of_session.size()) <= s) agent_of_session.resize(s + 1, -1);
    agent_of_session[s] = a;
  }
  for (int t = 0; t < T; ++t) {
    double fleet = 0.0;
    for (int i = 0; i < schedule.stations; ++i) {
      const int s = schedule.session(i, t);
      if (s < 0 || s >= static_cast<int>(agent_of_session.size()) || agent_of_session[s] < 0) continue;
      x(agent_of_session[s], t) = schedule.power_kw(i, t);
      fleet += schedule.power_kw(i, t);
    }
    x(m, t) = day.problem.b[t] - fleet;
  }
  return x;
}

std::vector<double> PlannedByStation(const DayProblem& day, const FleetInputs& in, const AgentMatrix& x,
                                     int64_t k) {
  std::vector<double> planned(in.config.stations, 0.0);
  const int t = static_cast<int>(k - day.first_slot);
  for (size_t a = 0; a < day.session_of_agent.size(); ++a) {
    const Session& s = in.sessions[day.session_of_agent[a]];
    if (s.arrival_slot <= k && k < s.departure_slot) planned[s.station] = x(static_cast<int>(a), t);
  }
  return planned;
}

}  // namespace pevsched
