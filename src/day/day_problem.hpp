#pragma once
// The whole day as one problem, for the offline perfect-foresight optimum and for scoring any
// day's schedule by the same objective (docs/design.md §3.11). Pure: no files.
//
//   Agents: every session that is plugged in during [k0, k1] (one energy term each, unlike an
//   MPC horizon's one per station), then the grid agent. T = k1 - k0 + 1.
//   Session j: active while plugged in; PevStationCost with its station's tariff, eta, wear
//   and box penalty, p_max = min(charger, EV AC limit). Its energy term counts the slots before
//   it leaves. A session still plugged in at k1 + 1 is scored on what it must have received by
//   then to still be served in full at the most its charger can do afterwards:
//     E' = max(E - eta * p_max * slot_h * (departure - (k1 + 1)), 0),
//   and may take up to its whole request E by then at no cost (the target's surplus E - E').
//   Coupling: sum_j x_j(t) + s(t) = P(k0 + t); the grid agent's cost as configured.
#include <cstdint>
#include <vector>

#include "core/problem/problem.hpp"
#include "day/day_schedule.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {

struct DayProblem {
  int64_t first_slot = 0;
  Problem problem;                    // sessions..., grid agent
  std::vector<int> session_of_agent;  // index into the sessions, per session agent
};

DayProblem BuildDayProblem(const FleetInputs& in, int64_t k0, int64_t k1);

// The schedule as the day problem's x: each session's power while plugged in, and
// s(t) = P(t) - sum_j x_j(t), so the coupling holds exactly and F(x) scores the schedule.
AgentMatrix DayScheduleAsAgents(const DayProblem& day, const DaySchedule& schedule);

// Slot k of the day problem's x as the planned power of each station (its session's x_j).
std::vector<double> PlannedByStation(const DayProblem& day, const FleetInputs& in, const AgentMatrix& x,
                                     int64_t k);

}  // namespace pevsched
