#pragma once
// A whole fleet in one test process: pev-grid's, pev-benchmark's and every pev-station's
// session (src/fleet/*_session.hpp), each on its own thread with its own endpoint of one
// InProcessHub (src/transport/in_process_bus.hpp), plus an optional recorder of every gradient
// and an optional intruder. The same code as the binaries runs; only the bus differs.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/dynamics/allocation_solver.hpp"
#include "fleet/benchmark_session.hpp"
#include "fleet/fleet_auth.hpp"
#include "fleet/fleet_process.hpp"
#include "fleet/grid_session.hpp"
#include "fleet/station_session.hpp"
#include "protocol/codec.hpp"
#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/scratch.hpp"
#include "protocol/active_slots.hpp"
#include "transport/in_process_bus.hpp"

#include "pev/gradient_t.hpp"

namespace pevsched::in_process_test {

namespace fs = std::filesystem;

using pevsched::testing::ReadJson;
using pevsched::testing::Scratch;
using pevsched::testing::SourceDir;

// The default fleet, smaller: 8 stations whose sessions are sampled from `sessions:` (the
// shipped scenario is for 40), a short horizon. `extra` adds or overrides keys.
inline std::vector<std::string> SmallFleet(int iterations, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"fleet.stations=8", "fleet.sessions_file=\"\"",
                                   "termination.max_iterations=" + std::to_string(iterations)};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sets;
}

// Horizon k (< 0: the config's) of config/fleet.yaml with `sets`, from the state in `state`.
inline FleetProcess LoadFleet(const std::vector<std::string>& sets, const fs::path& state, int64_t k = -1) {
  return LoadFleetProcess(SourceDir() + "/config/fleet.yaml", sets, k, state.string());
}

// Loss-free runs wait as long as it takes (nothing is lost, so nobody waits for a timeout):
// a slow round on a loaded machine must not drop an edge and leave the simulator's trajectory.
inline NegotiationOptions Patient() {
  NegotiationOptions o;
  o.round_timeout_ms = 20000;
  return o;
}

struct RunOptions {
  NegotiationOptions negotiation = Patient();
  int benchmark_wait_ms = 30000;
  // Seeded hub loss on every agent's endpoint (not the recorder's).
  double drop = 0.0;
  uint64_t drop_seed = 0;
  std::string drop_channels = ".*";
  // Kill agent `crash_agent` (a station, or n for the grid) as it is about to publish its
  // `crash_at_gradient`-th gradient, i.e. gradient(crash_at_gradient - 1), or earlier if it
  // had to repeat some (repeats are publishes too).
  int crash_agent = -1;
  int64_t crash_at_gradient = 0;
  bool record = false;  // keep every gradient_t on the bus
  // Every agent talks through an AuthBus with its own party's keys of these, dealt by
  // DealFleetKeys (as the binaries do with security.auth: required; the benchmark holds the
  // grid's); the recorder and the intruder do not.
  std::optional<std::vector<PartyKeys>> keys;
  // Runs on its own thread with its own endpoint until `stop` (foreign traffic).
  std::function<void(InProcessHub&, InProcessBus&, const std::atomic<bool>& stop)> intruder;
  // Changes the agents' copies of the fleet before they start (index as `crashed`), e.g. one
  // station loaded under another config.
  std::function<void(std::vector<FleetProcess>& copies)> tweak;
};

struct FleetRun {
  GridReport grid;
  BenchmarkReport benchmark;
  std::vector<StationReport> stations;
  std::vector<char> crashed;  // per agent: stations 0..n-1, the grid n, the benchmark n+1
  std::vector<std::string> errors;  // exceptions other than a crash, by agent
  std::map<std::pair<int, int>, pev::gradient_t> gradients;  // (iteration, sender), if recorded
  int64_t hub_dropped = 0;

  // Everything every agent dropped, by reason.
  DropCounters Drops() const {
    DropCounters d = grid.drops;
    d += benchmark.drops;
    for (const StationReport& s : stations) d += s.drops;
    return d;
  }
};

// Runs one horizon: every agent gets its own copy of `fp` (as every process loads its own).
inline FleetRun RunFleet(const FleetProcess& fp, const fs::path& out, const fs::path& state,
                         const RunOptions& o = {}) {
  const int n = fp.horizon.stations;
  FleetRun run;
  run.stations.resize(n);
  run.crashed.assign(n + 2, 0);
  std::mutex errors_mutex;
  InProcessHub hub;
  std::vector<std::unique_ptr<InProcessBus>> buses;
  for (int a = 0; a < n + 2; ++a) {
    buses.push_back(hub.Connect());
    if (o.drop > 0.0) buses.back()->SetDrop(o.drop, o.drop_seed, o.drop_channels);
  }
  if (o.crash_agent >= 0) buses[o.crash_agent]->CrashAtPublish(fp.channels.gradient, o.crash_at_gradient);
  std::vector<FleetProcess> copies(n + 2, fp);
  // The party whose key file agent a holds: its own, the grid's for the benchmark.
  auto party = [n](int a) { return a == n + 1 ? n : a; };
  for (int a = 0; a < n + 2; ++a) {
    copies[a].negotiation = o.negotiation;
    if (o.keys) copies[a].keys = (*o.keys)[party(a)];
  }
  if (o.tweak) o.tweak(copies);
  // What each agent's session talks on: its endpoint, or an AuthBus over it.
  std::vector<std::unique_ptr<Bus>> secured;
  std::vector<Bus*> talk;
  for (int a = 0; a < n + 2; ++a) {
    const int self = a == n + 1 ? kBenchmarkSender : a;
    if (o.keys) {
      secured.push_back(std::make_unique<AuthBus>(
          *buses[a], (*o.keys)[party(a)],
          FleetAuthPolicy(fp.channels, fp.horizon.graph, n, self, fp.security.max_clock_skew_s)));
      talk.push_back(secured.back().get());
    } else {
      talk.push_back(buses[a].get());
    }
  }

  // Every agent's thread: a crash unwinds it like SIGKILL (nothing after that moment runs).
  auto agent = [&](int a, auto body) {
    return std::thread([&, a, body] {
      try {
        body();
      } catch (const EndpointCrashed&) {
        run.crashed[a] = 1;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(errors_mutex);
        run.errors.push_back("agent " + std::to_string(a) + ": " + e.what());
      }
    });
  };

  std::atomic<bool> stop{false};
  std::vector<std::thread> helpers;
  std::unique_ptr<InProcessBus> recorder_bus, intruder_bus;
  if (o.record) {
    recorder_bus = hub.Connect();
    recorder_bus->Subscribe("^" + fp.channels.gradient + "$", [&](const ReceivedMessage& m) {
      pev::gradient_t g;
      if (!Decode(m, &g)) return;
      // Lean on the bus (the sender's active slots only): unpack x and z to full rows, x off
      // the active slots being x0, as every receiver's inbox does.
      const FleetHorizon& h = fp.horizon;
      const int id = g.header.sender_id;
      if (id < 0 || id > h.stations) return;
      const std::vector<int> slots = ActiveSlotList(h.problem.ActiveRow(id), h.problem.slots);
      std::vector<double> x(h.x0.row(id).data(), h.x0.row(id).data() + h.problem.slots), z(h.problem.slots, 0.0);
      if (!Scatter(g.x, slots, &x) || !Scatter(g.z, slots, &z)) return;
      g.x = std::move(x);
      g.z = std::move(z);
      run.gradients.emplace(std::make_pair(g.header.iteration, id), g);
    });
    helpers.emplace_back([&] {
      while (!stop) recorder_bus->Handle(20);
      while (recorder_bus->Handle(0) > 0) {
      }
    });
  }
  if (o.intruder) {
    intruder_bus = hub.Connect();
    helpers.emplace_back([&] { o.intruder(hub, *intruder_bus, stop); });
  }

  std::vector<std::thread> threads;
  threads.push_back(agent(n + 1, [&] {
    run.benchmark = RunBenchmarkSession(copies[n + 1], *talk[n + 1], BenchmarkSessionOptions{out.string()});
  }));
  for (int i = 0; i < n; ++i)
    threads.push_back(agent(i, [&, i] {
      run.stations[i] = RunStationSession(copies[i], *talk[i], StationSessionOptions{i, out.string(), state.string()});
    }));
  // As tools/run_horizon.sh waits for pev-benchmark's "ready" line: everyone listens (its
  // inbox has subscribed its 7 channels) before the grid announces. The stations would also
  // catch a later announcement; the benchmark must not miss the first problems.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (int a = 0; a < n + 2; ++a)
    while (a != n && buses[a]->subscriptions() < 7 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  threads.push_back(agent(n, [&] {
    run.grid = RunGridSession(copies[n], *talk[n],
                              GridSessionOptions{out.string(), state.string(), o.benchmark_wait_ms});
  }));
  for (std::thread& t : threads) t.join();
  stop = true;
  for (std::thread& t : helpers) t.join();
  for (int a = 0; a < n + 2; ++a) run.hub_dropped += buses[a]->dropped();
  return run;
}

// The simulator's engine on the same horizon: the reference a loss-free fleet must reproduce.
struct Simulated {
  AllocationSummary summary;
  std::map<int64_t, AgentMatrix> x;  // x(k) for every iteration seen
};
inline Simulated Simulate(const FleetHorizon& h) {
  Simulated s;
  const AllocationSolver solver(h);
  std::string error;
  EXPECT_TRUE(solver.IsValid(&error)) << error;
  s.summary = solver.Solve(h.x0, [&](const IterationView& v) { s.x.emplace(v.iteration, v.x); });
  return s;
}

// The plan's Σ x_i + s against P, relative to max(max |P|, 1), recomputed from the matrix.
inline double BalanceOf(const FleetHorizon& h, const AgentMatrix& x) {
  double worst = 0.0, scale = 1.0;
  for (int t = 0; t < h.problem.slots; ++t) {
    double sum = 0.0;
    for (int i = 0; i <= h.stations; ++i) sum += h.problem.a[i] * x(i, t);
    worst = std::max(worst, std::fabs(sum - h.problem.b[t]));
    scale = std::max(scale, std::fabs(h.problem.b[t]));
  }
  return worst / scale;
}

// Every state file is complete JSON and no temp file is left over; returns how many there are.
inline int ExpectValidStateFiles(const fs::path& state) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(state)) {
    ++files;
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << "left-over temp file " << entry.path();
    EXPECT_NO_THROW(ReadJson(entry.path())) << entry.path();
  }
  return files;
}

inline std::string Describe(const FleetRun& r) {
  std::string s = "grid exit " + std::to_string(static_cast<int>(r.grid.exit)) + " " + r.grid.stats.dump() +
                  "; benchmark exit " + std::to_string(static_cast<int>(r.benchmark.exit));
  for (size_t i = 0; i < r.stations.size(); ++i)
    s += "; station " + std::to_string(i) + " exit " + std::to_string(static_cast<int>(r.stations[i].exit));
  for (const std::string& e : r.errors) s += "; error: " + e;
  return s;
}

}  // namespace pevsched::in_process_test
