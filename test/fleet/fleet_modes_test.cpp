// The fleet's other modes and its defaults, on the real udpm bus, each run against pev-sim on
// the same horizon (8 stations, so three small fleets): grid tracking mode with spread
// termination, at the default round timeout, dt and budgets; then the next horizon warm (the
// default: 300 iterations), and again with fleet.warm_start=false stopped by
// termination.max_time.
#include <gtest/gtest.h>

#include <cmath>

#include "support/fleet_harness.hpp"

namespace pevsched::fleet_test {
namespace {

// Tracking mode (κ s², no σ_g), 8 stations whose sessions the sampler draws. No budget, no dt
// and no round timeout given: the defaults (3000 cold, 300 warm, dt 0.003, 2000 ms) apply.
const std::string kSmallTracking =
    " --set fleet.stations=8 --set 'fleet.sessions_file=\"\"'"
    " --set 'grid={mode: tracking, quadratic: 1.0e-3, transformer_kw: 150, households: 25}'"
    // The spread tolerance below was calibrated on the soft box: with the exact one the fill
    // start is within it after 66 iterations, too close to the first window to show anything.
    " --set station.penalty=squared_hinge";
constexpr double kDefaultDt = 0.003;

struct Compared {
  nlohmann::json fleet, sim;
  TrajectoryDistance distance;
};

// Horizon k by the fleet and by pev-sim, from the same state directory.
Compared RunBoth(const fs::path& dir, int port, int k, const fs::path& state, const std::string& sets) {
  Compared c;
  const std::string horizon = " --set fleet.horizon=" + std::to_string(k);
  const ShellRun sim = Shell(BinDir() + "/pev-sim --config " + SourceDir() + "/config/fleet.yaml --out " +
                             (dir / "sim").string() + " --no-plots" + (fs::exists(state) ? " --state " + state.string() : "") +
                             horizon + sets);
  EXPECT_EQ(sim.code, 0) << sim.output;
  const ShellRun fleet = RunHorizon(dir / "fleet", port, "--no-plots --state " + state.string() + horizon + sets);
  EXPECT_EQ(fleet.code, 0) << fleet.output;
  if (sim.code != 0 || fleet.code != 0) return c;
  c.fleet = ReadJson(dir / "fleet" / "summary.json");
  c.sim = ReadJson(dir / "sim" / "summary.json");
  c.distance = FleetAgainstSim(c.fleet, dir / "sim");
  EXPECT_LE(c.distance.cost_rel, 1e-9);
  EXPECT_LE(c.distance.state_kw, 1e-9);
  EXPECT_EQ(c.fleet["timed_out_rounds"].get<int64_t>(), 0);
  EXPECT_TRUE(c.fleet["committed"].get<bool>()) << c.fleet["reason"];
  // The fleet stopped where, when and why pev-sim did.
  EXPECT_EQ(c.fleet["termination"], c.sim["runs"][0]["termination"]);
  EXPECT_EQ(c.distance.iterations, static_cast<size_t>(c.fleet["iterations"].get<int>() + 1));
  return c;
}

// What pev-grid resolves for horizon k on `state`, with `sets` (its --describe).
nlohmann::json Describe(int k, const fs::path& state, const std::string& sets) {
  const ShellRun r = Shell(BinDir() + "/pev-grid --config " + SourceDir() + "/config/fleet.yaml --describe --state " +
                           state.string() + " --set fleet.horizon=" + std::to_string(k) + sets);
  EXPECT_EQ(r.code, 0) << r.output;
  return nlohmann::json::parse(r.output.substr(r.output.find('{')));
}

TEST(FleetModes, TrackingSpreadWarmAndColdHorizonsEqualTheSimulatorAtTheDefaults) {
  const fs::path dir = Scratch("modes");
  const fs::path state = dir / "state";
  const int k = 64;
  const int port = 25200;  // and port + 100, port + 200: one block of 100 per fleet
  // This small fleet has no EV plugged in at k + 1, which fleet.idle_stop would end after one
  // iteration; off, the horizon runs the budgets under test.
  const std::string sets = kSmallTracking + " --set fleet.idle_stop=false";
  // The defaults docs/config.md "config/fleet.yaml keys" states, as the grid resolves them for a cold horizon.
  const nlohmann::json cold = Describe(k, state, sets);
  EXPECT_EQ(cold["max_iterations"], 3000);
  EXPECT_EQ(cold["dt"], kDefaultDt);
  EXPECT_EQ(cold["round_timeout_ms"], 2000);
  EXPECT_EQ(cold["warm_started"], false);
  // 1. Spread termination inside the fleet: with tolerance 1e-3 the neighbour-only consensus
  //    (pev-sim's, on this seed, with the default adaptive-sign) fires at iteration 420, far
  //    from the first window and from the 3000 budget; its time is 420 default steps. (With
  //    accel-sign, the default until 2026-12-22, 0.031 fired at 666; adaptive-sign is within
  //    5e-6 of F* after 18 iterations here, so 0.031 fires at its second window.)
  const Compared a = RunBoth(dir / "spread", port, k, state, sets + " --set termination.spread_tolerance=0.001");
  ASSERT_FALSE(a.fleet.is_null());
  EXPECT_EQ(a.fleet["termination"]["criterion"], "gradient_spread");
  const int stop = a.fleet["termination"]["iteration"].get<int>();
  EXPECT_GT(stop, 100);
  EXPECT_LT(stop, 3000);
  EXPECT_NEAR(a.fleet["termination"]["time"].get<double>(), stop * kDefaultDt, 1e-9);
  EXPECT_FALSE(a.fleet["warm_started"].get<bool>());
  EXPECT_GT(a.distance.moved_kw, 0.05);

  // 2. The next horizon starts warm from the plan just committed, and runs the warm budget.
  const nlohmann::json warm = Describe(k + 1, state, sets);
  EXPECT_EQ(warm["warm_started"], true);
  EXPECT_EQ(warm["max_iterations"], 300);
  const Compared b = RunBoth(dir / "warm", port + 100, k + 1, state, sets);
  ASSERT_FALSE(b.fleet.is_null());
  EXPECT_TRUE(b.fleet["warm_started"].get<bool>());
  EXPECT_EQ(b.fleet["termination"]["criterion"], "iteration_budget");
  EXPECT_EQ(b.fleet["iterations"].get<int>(), 300);

  // 3. The same horizon with fleet.warm_start=false: a cold start on the same state, stopped by
  //    termination.max_time = 0.3 (100 default steps).
  const Compared c = RunBoth(dir / "cold", port + 200, k + 1, state,
                             sets + " --set fleet.warm_start=false --set termination.max_time=0.3");
  ASSERT_FALSE(c.fleet.is_null());
  EXPECT_FALSE(c.fleet["warm_started"].get<bool>());
  EXPECT_EQ(c.fleet["termination"]["criterion"], "time_budget");
  EXPECT_EQ(c.fleet["iterations"].get<int>(), 100);
}

}  // namespace
}  // namespace pevsched::fleet_test
