#pragma once
// The day's outputs as text (docs/day.md "Day summary keys"): KPIs as JSON, one CSV row per slot
// (day.csv) and one per session (sessions.csv), which tools/plots/plot_day.py draws.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "day/day_kpis.hpp"
#include "day/day_schedule.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {

// The KPI keys of one schedule, with cost_ratio_vs_offline when offline_cost is given and
// delivered_vs_max_share when max_deliverable_kwh (day/day_deliverable.hpp) is.
nlohmann::json KpisJson(const FleetConfig& config, const DayKpis& kpis, std::optional<double> offline_cost,
                        std::optional<double> max_deliverable_kwh = std::nullopt);

struct DaySchedules {
  const DaySchedule* fleet = nullptr;
  const DaySchedule* uncontrolled = nullptr;  // each of these may be null (not computed)
  const DaySchedule* centralised_mpc = nullptr;
  const DaySchedule* offline = nullptr;
  // pev-day --peer NAME=FILE (day/peer_schedule.hpp): the last columns, peer_NAME_kw in day.csv
  // and peer_NAME_delivered_kwh in sessions.csv.
  std::vector<std::pair<std::string, const DaySchedule*>> peers;
};

// pev-day's second line: delivered, fully served and cost of each schedule summary.json has
// among baselines.uncontrolled, baselines.centralised_mpc and offline.
std::string BaselinesLine(const nlohmann::json& summary);

std::string DayCsv(const FleetInputs& in, const DayProblem& day, const DaySchedules& s);
std::string DaySessionsCsv(const FleetInputs& in, const DayProblem& day, const DaySchedules& s);

}  // namespace pevsched
