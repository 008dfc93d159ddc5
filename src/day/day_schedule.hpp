#pragma once
// A day of receding-horizon charging as it happened: what every station drew in every committed
// slot k0..k1 and for which session. The fleet's comes from the station state files
// (day/day_state.hpp); the baselines' from ApplyDay. Pure: no files.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "charging/config/fleet_config.hpp"

namespace pevsched {

struct DaySchedule {
  int64_t first_slot = 0;      // k0
  int slots = 0;               // k1 - k0 + 1
  int stations = 0;
  Eigen::MatrixXd power_kw;    // stations x slots: drawn from the grid
  Eigen::MatrixXd energy_kwh;  // stations x slots: stored in the EV (eta * slot_h * power)
  Eigen::MatrixXi session;     // stations x slots: index into the sessions, -1 if none plugged in

  DaySchedule() = default;
  DaySchedule(int64_t k0, int num_slots, int num_stations);
  int64_t last_slot() const { return first_slot + slots - 1; }
  double FleetPowerKw(int t) const { return power_kw.col(t).sum(); }
  // Energy each session received in the day.
  std::vector<double> DeliveredBySession(size_t sessions) const;
};

// Planned power per station for slot k, given what every session has received so far.
using SlotPlanner = std::function<std::vector<double>(int64_t k, const std::vector<double>& delivered_kwh)>;

// Runs k0..k1 applying each slot's plan through ApplyCharge (charging/state/charging.hpp): the same
// physics the stations apply to the fleet's plans.
DaySchedule ApplyDay(const FleetInputs& in, int64_t k0, int64_t k1, const SlotPlanner& planner);

}  // namespace pevsched
