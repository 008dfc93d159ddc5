#pragma once
// What every station applied at slot k of a committed horizon, in its state file, is the
// charger on the committed plan's x(i, 0) as plan.json has it, recomputed by hand
// (test/support/hand_charger.hpp) from the scenario's sessions and the energy the state file says each
// got before k. For the in-process fleet and the real processes alike.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fleet/fleet_process.hpp"
#include "support/hand_charger.hpp"
#include "charging/state/station_state.hpp"

namespace pevsched::testing {

// The session plugged in at station i in slot k (index into the scenario's), or -1.
inline int PluggedSession(const FleetProcess& fp, int i, int64_t k) {
  for (size_t s = 0; s < fp.sessions.size(); ++s)
    if (fp.sessions[s].station == i && fp.sessions[s].arrival_slot <= k && k < fp.sessions[s].departure_slot)
      return static_cast<int>(s);
  return -1;
}

// Station i's expected power at the horizon's slot for `planned_kw`.
inline double HandAppliedKw(const FleetProcess& fp, const StationState& st, int i, double planned_kw) {
  const int64_t k = fp.horizon.horizon_id;
  const int j = PluggedSession(fp, i, k);
  double delivered = 0.0;
  for (const auto& [slot, c] : st.committed)
    if (slot < k && j >= 0 && c.session == j) delivered += c.energy_kwh;
  const StationSpec& spec = fp.station_specs[i];
  const Session* ev = j >= 0 ? &fp.sessions[j] : nullptr;
  return HandChargerKw(ev != nullptr, planned_kw, spec.p_max_kw, ev ? ev->max_power_kw : 0.0,
                       ev ? ev->energy_kwh : 0.0, delivered, spec.eta);
}

// Checks every station's slot k in `state`; `committed_kw` (per station, if given) is what each
// also reported. Returns how many stations drew more than 0.1 kW (a run in which none does
// shows nothing).
inline int ExpectAppliedIsTheChargerOnThePlan(const FleetProcess& fp, const nlohmann::json& plan_json,
                                              const std::filesystem::path& state,
                                              const std::vector<double>& committed_kw = {}) {
  const int64_t k = fp.horizon.horizon_id;
  int drawing = 0;
  for (int i = 0; i < fp.horizon.stations; ++i) {
    const StationState st = LoadStationState(state.string(), i, fp.sessions, fp.station_specs[i]);
    const double planned = plan_json["x_kw"][i][0].get<double>();
    const double expected = HandAppliedKw(fp, st, i, planned);
    if (st.committed.count(k) != 1) {
      ADD_FAILURE() << "station " << i << " applied nothing at " << k;
      continue;
    }
    EXPECT_EQ(st.committed.at(k).session, PluggedSession(fp, i, k)) << "station " << i;
    EXPECT_EQ(st.committed.at(k).power_kw, expected) << "station " << i << " planned " << planned;
    if (!committed_kw.empty()) {
      EXPECT_EQ(committed_kw.at(i), expected) << "station " << i << " reported";
    }
    drawing += expected > 0.1 ? 1 : 0;
  }
  return drawing;
}

}  // namespace pevsched::testing
