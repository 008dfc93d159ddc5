// The services' exit codes that no fleet run takes by itself (docs/fleet.md "Fleet (one horizon over LCM)", exit codes):
// 3, the horizon never started; 2, a station under another config than the grid's; 4, no
// balanced plan committed (the commit check on unbalanced plans, and a station told so).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fleet/plan_builder.hpp"
#include "fleet/fleet_publisher.hpp"
#include "support/in_process_fleet.hpp"
#include "pev/plan_t.hpp"
#include "charging/state/station_state.hpp"
#include "protocol/codec.hpp"

namespace pevsched::in_process_test {
namespace {

FleetProcess Impatient(FleetProcess fp) {
  fp.negotiation.startup_timeout_ms = 300;
  return fp;
}

TEST(ServiceExit, AStationNoGridAnnouncesToExitsThreeAndWritesNoState) {
  const fs::path dir = Scratch("exit3_station");
  const FleetProcess fp = Impatient(LoadFleet(SmallFleet(10), dir / "state"));
  InProcessHub hub;
  const auto bus = hub.Connect();
  const StationReport r = RunStationSession(fp, *bus, StationSessionOptions{0, (dir / "out").string(),
                                                                            (dir / "state").string()});
  EXPECT_EQ(r.exit, ServiceExit::kNoHorizon);
  EXPECT_FALSE(r.negotiated);
  EXPECT_FALSE(fs::exists(dir / "state" / "station_0.json"));
}

TEST(ServiceExit, AGridNoStationAnswersExitsThreeAndCommitsNothing) {
  const fs::path dir = Scratch("exit3_grid");
  const FleetProcess fp = Impatient(LoadFleet(SmallFleet(10), dir / "state"));
  InProcessHub hub;
  const auto bus = hub.Connect();
  const GridReport r = RunGridSession(fp, *bus, GridSessionOptions{(dir / "out").string(), (dir / "state").string(), 100});
  EXPECT_EQ(r.exit, ServiceExit::kNoHorizon);
  EXPECT_FALSE(fs::exists(dir / "state" / "grid.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "plan.json"));
}

// Station 3 loaded with one `--set` more than the grid (the announcement carries the hash of
// the config file and the overrides): it exits 2 before it negotiates and writes no state; the
// grid, which heard its problem, judges it silent and commits without it.
TEST(ServiceExit, AStationUnderAnotherConfigExitsTwo) {
  const fs::path dir = Scratch("exit2_hash");
  const std::vector<std::string> sets = SmallFleet(40);
  const FleetProcess fp = LoadFleet(sets, dir / "state");
  std::vector<std::string> other = sets;
  other.push_back("noise.std=0.02");
  const FleetProcess elsewhere = LoadFleet(other, dir / "state");
  ASSERT_NE(elsewhere.horizon.config_hash, fp.horizon.config_hash);
  RunOptions o;
  o.negotiation.round_timeout_ms = 100;
  o.negotiation.dead_after_ms = 1000;
  o.tweak = [&](std::vector<FleetProcess>& copies) {
    copies[3] = elsewhere;
    copies[3].negotiation = o.negotiation;
  };
  const FleetRun r = RunFleet(fp, dir / "out", dir / "state", o);
  EXPECT_TRUE(r.errors.empty());
  EXPECT_EQ(r.stations[3].exit, ServiceExit::kBadInput);
  EXPECT_FALSE(r.stations[3].negotiated);
  EXPECT_FALSE(fs::exists(dir / "state" / "station_3.json"));
  for (int i = 0; i < fp.horizon.stations; ++i)
    if (i != 3) {
      EXPECT_EQ(r.stations[i].exit, ServiceExit::kOk) << i;
    }
  EXPECT_EQ(r.grid.exit, ServiceExit::kOk);
  EXPECT_EQ(r.grid.plan.missing, std::vector<int>{3});
}

// The commit check (the rule BuildPlan applies last): exactly balanced commits; a plan off by
// 2e-9 of max |P|, or with one non-finite entry, does not.
TEST(ServiceExit, TheCommitCheckRefusesAnUnbalancedPlan) {
  const fs::path dir = Scratch("commit_check");
  const FleetProcess fp = LoadFleet(SmallFleet(10), dir / "state");
  const Problem& p = fp.horizon.problem;
  const int n = fp.horizon.stations, T = p.slots;
  // A balanced plan by construction: stations at 0, the grid agent holding all of P.
  AgentMatrix x = AgentMatrix::Zero(n + 1, T);
  double scale = 1.0;
  for (int t = 0; t < T; ++t) {
    x(n, t) = p.b[t] / p.a[n];
    scale = std::max(scale, std::fabs(p.b[t]));
  }
  double error = -1.0;
  EXPECT_TRUE(PlanCanCommit(p, x, &error));
  EXPECT_LE(error, 1e-15);
  AgentMatrix off = x;  // the grid agent is active in every slot
  off(n, 0) += 2e-9 * scale / p.a[n];
  EXPECT_FALSE(PlanCanCommit(p, off, &error));
  EXPECT_NEAR(error, 2e-9, 1e-12);
  AgentMatrix nan = x;
  nan(n, T - 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(PlanCanCommit(p, nan, &error));
}

// A station that hears the grid say "not committed" exits 4 and applies the plan in force
// (here none: the fallback of a first horizon). The grid's own plan goes to a channel nobody
// else listens to, and the verdict is forged on its behalf (no fleet key in this run) once its
// final gradient is seen: what the station does with it is what is tested.
TEST(ServiceExit, AStationToldNothingWasCommittedExitsFourAndFallsBack) {
  const fs::path dir = Scratch("exit4");
  const FleetProcess fp = LoadFleet(SmallFleet(30), dir / "state");
  const FleetHorizon& h = fp.horizon;
  RunOptions o;
  // Told before they sent their allocations, the stations send none: the grid then waits only
  // 4 round timeouts + 1 s for them.
  o.negotiation.round_timeout_ms = 200;
  o.tweak = [&](std::vector<FleetProcess>& copies) { copies[h.stations].channels.plan += "_ELSEWHERE"; };
  o.intruder = [&](InProcessHub&, InProcessBus& bus, const std::atomic<bool>& stop) {
    bool finished = false;
    bus.Subscribe("^" + fp.channels.gradient + "$", [&](const ReceivedMessage& m) {
      pev::gradient_t g;
      if (Decode(m, &g) && g.header.sender_id == h.stations && g.finished != pev::gradient_t::GOING_ON) finished = true;
    });
    FleetPublisher forger(bus, h.fleet_id, h.horizon_id, h.stations);
    while (!stop) {
      bus.Handle(2);
      if (!finished) continue;
      pev::plan_t plan{};
      plan.slots = h.problem.slots;
      plan.stations = h.stations;
      plan.x.assign(h.stations, std::vector<double>(h.problem.slots, 0.0));
      plan.s.assign(h.problem.slots, 0.0);
      plan.committed = pev::plan_t::NOT_COMMITTED;
      plan.reason = "plan does not balance";
      forger.Publish(fp.channels.plan, &plan, h.termination.max_iterations);
    }
  };
  const FleetRun r = RunFleet(fp, dir / "out", dir / "state", o);
  EXPECT_TRUE(r.errors.empty());
  for (int i = 0; i < h.stations; ++i) {
    EXPECT_EQ(r.stations[i].exit, ServiceExit::kNotCommitted) << i;
    EXPECT_EQ(r.stations[i].stats["applied"], "fallback") << i;
    const StationState st = LoadStationState((dir / "state").string(), i, fp.sessions, fp.station_specs[i]);
    ASSERT_EQ(st.committed.count(h.horizon_id), 1u) << i;
    EXPECT_EQ(st.committed.at(h.horizon_id).source, "fallback") << i;
    EXPECT_EQ(st.plans.count(h.horizon_id), 0u) << i;
  }
}

}  // namespace
}  // namespace pevsched::in_process_test
