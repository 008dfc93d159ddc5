#pragma once
// Runs real fleets from the shell (tools/run_horizon.sh) and pev-sim, and reads back what they
// wrote: the summary, the plan, the state files and the recorded LCM log.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/run.hpp"
#include "support/scratch.hpp"
#include "support/time_scale.hpp"

#include "protocol/active_slots.hpp"
#include "transport/auth_envelope.hpp"
#include "protocol/codec.hpp"
#include "transport/event_log.hpp"

#include "pev/agent_problem_t.hpp"
#include "pev/gradient_t.hpp"

namespace pevsched::fleet_test {

namespace fs = std::filesystem;

using pevsched::testing::BinDir;
using pevsched::testing::ReadJson;
using pevsched::testing::Scratch;
using pevsched::testing::Shell;
using pevsched::testing::ShellRun;
using pevsched::testing::SourceDir;

// Settings every fleet test shares: a short horizon so the suite stays quick.
inline std::string CommonSets(int iterations) {
  return " --set termination.max_iterations=" + std::to_string(iterations);
}

// --log full: the tests read every iteration's gradients back from the log.
inline ShellRun RunHorizon(const fs::path& out, int port, const std::string& extra) {
  return Shell("PEV_BIN_DIR=" + BinDir() + " " + SourceDir() + "/tools/run_horizon.sh --log full --config " +
               SourceDir() + "/config/fleet.yaml --out " + out.string() + " --port " +
               std::to_string(port) + " --timeout-s " + pevsched::testing::ScaledSeconds(240) + " " + extra);
}

// The balance Σ x_i + s = P of a plan.json, recomputed from its rows (relative to the largest |P|).
inline double PlanBalanceError(const nlohmann::json& plan) {
  const auto& P = plan["available_kw"];
  double worst = 0.0, scale = 1.0;
  for (size_t t = 0; t < P.size(); ++t) {
    double sum = plan["s_kw"][t].get<double>();
    for (const auto& row : plan["x_kw"]) sum += row[t].get<double>();
    worst = std::max(worst, std::fabs(sum - P[t].get<double>()));
    scale = std::max(scale, std::fabs(P[t].get<double>()));
  }
  return worst / scale;
}

// Every gradient_t in the log, by (iteration, sender), with x and z unpacked to full rows (on
// the bus they are lean, the sender's active slots only): the slots and x0 come from each
// sender's agent_problem_t. The problems are read first, from the whole log: a recorder joined
// to several groups writes events in the order it serves its sockets, so a gradient that
// arrived after its sender's problem can stand before it in the log.
// With `sealed_horizon` >= 0, only sealed messages of that horizon count: a log recorded beside an
// intruder also holds its forgeries (no trailer) and its replays of earlier horizons.
inline std::map<std::pair<int, int>, pev::gradient_t> GradientsInLog(const fs::path& log, int64_t sealed_horizon = -1) {
  std::map<std::pair<int, int>, pev::gradient_t> out;
  std::map<int, pev::agent_problem_t> problems;
  std::vector<LogRecord> gradients;
  LogReader reader(log.string());
  EXPECT_TRUE(reader.good()) << reader.error();
  LogRecord rec;
  while (reader.Next(&rec)) {
    if (rec.channel == "PEV_PROBLEM") {
      pev::agent_problem_t p;
      if (Decode(rec.data.data(), rec.data.size(), &p)) problems[p.header.sender_id] = p;
    } else if (rec.channel == "PEV_GRADIENT") {
      gradients.push_back(rec);
    }
  }
  for (const LogRecord& r : gradients) {
    pev::gradient_t g;
    if (!Decode(r.data.data(), r.data.size(), &g)) continue;
    SealedView sealed;
    if (sealed_horizon >= 0 &&
        (!SplitSealed(r.data.data(), r.data.size(), &sealed) || g.header.horizon_id != sealed_horizon))
      continue;
    const auto p = problems.find(g.header.sender_id);
    EXPECT_NE(p, problems.end()) << "gradient of sender " << g.header.sender_id << " and no problem of it";
    if (p == problems.end()) continue;
    const std::vector<int> slots = ActiveSlotList(p->second.active.data(), p->second.slots);
    std::vector<double> x = p->second.x0, z(x.size(), 0.0);
    EXPECT_TRUE(Scatter(g.x, slots, &x) && Scatter(g.z, slots, &z));
    g.x = std::move(x);
    g.z = std::move(z);
    out.emplace(std::make_pair(g.header.iteration, g.header.sender_id), g);
  }
  return out;
}

// Per-iteration F(x_k) of the fleet, summed from the f every agent reported in gradient(k).
inline std::map<int, double> FleetCostByIteration(const std::map<std::pair<int, int>, pev::gradient_t>& g,
                                           int agents) {
  std::map<int, std::pair<int, double>> acc;
  for (const auto& [key, msg] : g) {
    acc[key.first].first += 1;
    acc[key.first].second += msg.f;
  }
  std::map<int, double> out;
  for (const auto& [k, v] : acc)
    if (v.first == agents) out[k] = v.second;
  return out;
}

struct SimTrajectory {
  std::map<int, double> cost;
  std::map<int, std::vector<double>> states;  // slot 0 per agent
};

inline SimTrajectory ReadSim(const fs::path& dir) {
  SimTrajectory s;
  std::ifstream csv(dir / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    s.cost[std::stoi(f[2])] = std::stod(f[9]);
  }
  std::ifstream states(dir / "states.csv");
  std::getline(states, line);
  while (std::getline(states, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    std::vector<double> x;
    for (size_t k = 2; k < f.size(); ++k) x.push_back(std::stod(f[k]));
    s.states[std::stoi(f[1])] = x;
  }
  return s;
}

// How far a fleet's logged trajectory is from pev-sim's on the same horizon: every iteration
// the log holds (F from every agent's gradient, and each agent's x at slot 0), against
// trajectory.csv and states.csv in `sim_dir`.
struct TrajectoryDistance {
  size_t iterations = 0;  // iterations with every agent's gradient in the log
  double cost_rel = 0.0, state_kw = 0.0;
  double moved_kw = 0.0;  // how far some agent's x moved from iteration 0 to the last
};
inline TrajectoryDistance FleetAgainstSim(const nlohmann::json& summary, const fs::path& sim_dir) {
  const int agents = summary["stations"].get<int>() + 1;
  const auto gradients = GradientsInLog(summary["log"].get<std::string>());
  const std::map<int, double> fleet_cost = FleetCostByIteration(gradients, agents);
  const SimTrajectory traj = ReadSim(sim_dir);
  TrajectoryDistance d;
  d.iterations = fleet_cost.size();
  for (const auto& [k, f] : fleet_cost) {
    EXPECT_TRUE(traj.cost.count(k) && traj.states.count(k)) << "pev-sim has no iteration " << k;
    if (!traj.cost.count(k) || !traj.states.count(k)) return d;
    d.cost_rel = std::max(d.cost_rel, std::fabs(f - traj.cost.at(k)) / std::fabs(traj.cost.at(k)));
    for (int i = 0; i < agents; ++i)
      d.state_kw = std::max(d.state_kw, std::fabs(gradients.at({k, i}).x[0] - traj.states.at(k)[i]));
  }
  if (!fleet_cost.empty()) {
    const int first = fleet_cost.begin()->first, last = fleet_cost.rbegin()->first;
    for (int i = 0; i < agents; ++i)
      d.moved_kw = std::max(d.moved_kw, std::fabs(gradients.at({last, i}).x[0] - gradients.at({first, i}).x[0]));
  }
  return d;
}

// Nobody gave up on the grid: no exit 5, no station whose negotiation ended "grid_silent".
inline void ExpectNobodyCalledTheGridSilent(const fs::path& dir, const nlohmann::json& s) {
  for (const auto& [name, code] : s["exit_codes"].items()) EXPECT_NE(code.get<int>(), 5) << name;
  for (int i = 0; i < s["stations"].get<int>(); ++i) {
    const nlohmann::json st = ReadJson(dir / ("station_" + std::to_string(i) + ".json"));
    EXPECT_NE(st["termination"].get<std::string>(), "grid_silent") << "station " << i;
    EXPECT_TRUE(st["grid_heard"].get<bool>()) << "station " << i;
  }
}

// The feeder cap (Σ x ≤ max(P, 0)) and every charger's box [0, 11] kW in every slot of a plan.
inline void ExpectWithinHardLimits(const nlohmann::json& plan) {
  const auto& P = plan["available_kw"];
  double scale = 1.0;
  for (const auto& p : P) scale = std::max(scale, std::fabs(p.get<double>()));
  for (size_t t = 0; t < P.size(); ++t) {
    double load = 0.0;
    for (const auto& row : plan["x_kw"]) {
      EXPECT_GE(row[t].get<double>(), 0.0);
      EXPECT_LE(row[t].get<double>(), 11.0);
      load += row[t].get<double>();
    }
    EXPECT_LE(load, std::max(P[t].get<double>(), 0.0) + 1e-9 * scale) << "slot " << t;
  }
}

}  // namespace pevsched::fleet_test
