#pragma once
// What the day tests (run_day_test, chaos_day_test) read alike: the scenario CSV, which session
// is plugged in where, and the check that a fleet horizon of the day ran the trajectory pev-sim
// runs on the same state directory.
#include <algorithm>
#include <cmath>
#include <map>

#include "support/fleet_harness.hpp"
#include "support/hand_charger.hpp"

namespace pevsched::fleet_test {

struct Ev {
  int station;
  int64_t arrival, departure;
  double energy_kwh, max_power_kw;
};

// The scenario as the test reads it: a naive parse of the CSV pev-scenario wrote.
inline std::vector<Ev> ReadScenario(const fs::path& csv) {
  std::vector<Ev> out;
  std::ifstream in(csv);
  bool header = true;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (header) { header = false; continue; }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    out.push_back({std::stoi(f[0]), std::stoll(f[1]), std::stoll(f[2]), std::stod(f[3]), std::stod(f[5])});
  }
  return out;
}

inline int PluggedAt(const std::vector<Ev>& evs, int station, int64_t k) {
  for (size_t j = 0; j < evs.size(); ++j)
    if (evs[j].station == station && evs[j].arrival <= k && k < evs[j].departure) return static_cast<int>(j);
  return -1;
}

// What station i's charger draws at slot k for `planned_kw`, by hand (test/support/hand_charger.hpp):
// the EV plugged in there (the scenario's), the default fleet's charger (11 kW, eta 0.95), and
// what `station_state` (the station's state file) says that EV received before k.
inline double HandAppliedKw(const std::vector<Ev>& evs, const nlohmann::json& station_state, int station, int64_t k,
                            double planned_kw) {
  const int j = PluggedAt(evs, station, k);
  double delivered = 0.0;
  for (const auto& [slot, c] : station_state["committed"].items())
    if (std::stoll(slot) < k && j >= 0 && c["session"].get<int>() == j) delivered += c["energy_kwh"].get<double>();
  const Ev* ev = j >= 0 ? &evs[j] : nullptr;
  return pevsched::testing::HandChargerKw(ev != nullptr, planned_kw, 11.0, ev ? ev->max_power_kw : 0.0,
                                          ev ? ev->energy_kwh : 0.0, delivered, 0.95);
}

// How far the fleet's horizon (its recorded log) is from pev-sim on `state` for the same horizon:
// the worst relative difference of F(x_m) and of any agent's x_m(0) over the iterations m.
struct SimComparison {
  int iterations_fleet = 0, iterations_sim = 0;
  double worst_cost = 0.0, worst_state = 0.0;
  double warm_start_kw = 0.0;  // the largest |x_0(0)| of a station: > 0 when the start was warm
};

// `sets`: the day's --set overrides (fleet.horizon is added). ADD_FAILUREs if pev-sim fails or
// an iteration of the fleet is missing from the simulator's trajectory.
inline SimComparison CompareHorizonWithSim(const fs::path& state, const fs::path& log, int64_t horizon, int stations,
                                           const std::string& sets, const fs::path& scratch) {
  SimComparison c;
  const ShellRun r = Shell(BinDir() + "/pev-sim --config " + SourceDir() + "/config/fleet.yaml --out " + scratch.string() +
                           " --no-plots --state " + state.string() + " --set fleet.horizon=" + std::to_string(horizon) + sets);
  EXPECT_EQ(r.code, 0) << r.output;
  if (r.code != 0) return c;
  const auto gradients = GradientsInLog(log, horizon);
  const std::map<int, double> fleet_cost = FleetCostByIteration(gradients, stations + 1);
  const SimTrajectory traj = ReadSim(scratch);
  c.iterations_fleet = static_cast<int>(fleet_cost.size());
  c.iterations_sim = static_cast<int>(traj.cost.size());
  for (const auto& [m, f] : fleet_cost) {
    if (!traj.cost.count(m)) {
      ADD_FAILURE() << "horizon " << horizon << ": iteration " << m << " of the fleet is not in pev-sim's trajectory";
      return c;
    }
    c.worst_cost = std::max(c.worst_cost, std::fabs(f - traj.cost.at(m)) / std::fabs(traj.cost.at(m)));
    for (int i = 0; i <= stations; ++i)
      c.worst_state = std::max(c.worst_state, std::fabs(gradients.at({m, i}).x[0] - traj.states.at(m)[i]));
  }
  if (traj.states.count(0))
    for (int i = 0; i < stations; ++i) c.warm_start_kw = std::max(c.warm_start_kw, std::fabs(traj.states.at(0)[i]));
  return c;
}

}  // namespace pevsched::fleet_test
