// The fleet's properties (docs/design.md §6.7) in one process: the grid's, the benchmark's and every
// station's session on threads over one InProcessHub, so each takes seconds, not minutes. The
// process tests (test/fleet/*_test.cpp, real binaries on udpm) stay the end-to-end proof; these
// check the protocol itself, and what the process tests do not: bit equality with the
// simulator over the whole trajectory (they allow 1e-9), loss of allocations and plans (--loss
// drops only gradients and fluxes), a crash at an exact iteration (not after a wall-clock
// delay), and the exact value the stations fall back to when the grid dies.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "centralised/ipopt_solver.hpp"
#include "core/problem/hard_limits.hpp"
#include "core/problem/optimality_gap.hpp"
#include "support/applied_power.hpp"
#include "support/in_process_fleet.hpp"
#include "charging/state/station_state.hpp"

#include "pev/plan_t.hpp"

namespace pevsched::in_process_test {
namespace {

// Counts the doubles of `a` and `b` that differ (bitwise equal is the aim) and the largest gap.
struct Mismatch {
  int64_t count = 0;
  double worst = 0.0;
  void Compare(double a, double b) {
    if (a == b) return;
    ++count;
    worst = std::max(worst, std::fabs(a - b));
  }
};

void ExpectAllOk(const FleetRun& r) {
  EXPECT_TRUE(r.errors.empty()) << Describe(r);
  EXPECT_EQ(r.grid.exit, ServiceExit::kOk) << Describe(r);
  EXPECT_EQ(r.benchmark.exit, ServiceExit::kOk) << Describe(r);
  for (size_t i = 0; i < r.stations.size(); ++i) EXPECT_EQ(r.stations[i].exit, ServiceExit::kOk) << "station " << i;
}

// The committed plan keeps every hard limit: x within [0, 11 kW], no slot above max(P, 0).
void ExpectWithinHardLimits(const FleetHorizon& h, const AgentMatrix& x) {
  const double scale = std::max(h.problem.b.cwiseAbs().maxCoeff(), 1.0);
  for (int t = 0; t < h.problem.slots; ++t) {
    double load = 0.0;
    for (int i = 0; i < h.stations; ++i) {
      EXPECT_GE(x(i, t), 0.0);
      EXPECT_LE(x(i, t), 11.0);
      load += x(i, t);
    }
    EXPECT_LE(load, std::max(h.problem.b[t], 0.0) + 1e-9 * scale) << "slot " << t;
  }
}

// Rounds any agent went on with at their timeout, without every message.
int64_t TimedOutRounds(const FleetRun& r) {
  int64_t rounds = r.grid.negotiation.timed_out_rounds;
  for (const StationReport& s : r.stations) rounds += s.negotiation.timed_out_rounds;
  return rounds;
}

// test/support/applied_power.hpp on an in-process run, with what each station reported.
int ExpectAppliedIsTheChargerOnThePlan(const FleetProcess& fp, const FleetRun& r, const fs::path& out,
                                       const fs::path& state) {
  std::vector<double> reported;
  for (const StationReport& s : r.stations) reported.push_back(s.stats["committed_kw"].get<double>());
  return pevsched::testing::ExpectAppliedIsTheChargerOnThePlan(fp, ReadJson(out / "plan.json"), state, reported);
}

TEST(FleetInProcess, NoLossTrajectoryAndResultEqualTheSimulatorBitForBit) {
  const fs::path dir = Scratch("no_loss");
  const FleetProcess fp = LoadFleet(SmallFleet(60), dir / "state");
  const FleetHorizon& h = fp.horizon;
  const int n = h.stations, T = h.problem.slots;
  RunOptions o;
  o.record = true;
  const FleetRun r = RunFleet(fp, dir / "out", dir / "state", o);
  ExpectAllOk(r);
  // No round went on at its timeout, at any agent: no edge was ever absent.
  EXPECT_EQ(r.grid.negotiation.timed_out_rounds, 0);
  for (int i = 0; i < n; ++i) EXPECT_EQ(r.stations[i].negotiation.timed_out_rounds, 0) << "station " << i;
  const Simulated sim = Simulate(h);

  // Every agent's state in every iteration, as heard on the bus, is the simulator's.
  ASSERT_EQ(r.grid.negotiation.iterations, sim.summary.iterations);
  EXPECT_EQ(r.grid.negotiation.criterion, ToString(sim.summary.criterion));
  Mismatch trajectory;
  for (int64_t k = 0; k <= sim.summary.iterations; ++k)
    for (int i = 0; i <= n; ++i) {
      const auto g = r.gradients.find({static_cast<int>(k), i});
      ASSERT_NE(g, r.gradients.end()) << "gradient(" << k << ") of agent " << i << " not on the bus";
      for (int t = 0; t < T; ++t) trajectory.Compare(g->second.x[t], sim.x.at(k)(i, t));
    }
  EXPECT_EQ(trajectory.count, 0) << "largest difference " << trajectory.worst;
  // And so is every agent's result (the stations' allocations, the grid agent's s).
  Mismatch result;
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < T; ++t) result.Compare(r.stations[i].negotiation.x[t], sim.summary.x(i, t));
  for (int t = 0; t < T; ++t) result.Compare(r.grid.negotiation.x[t], sim.summary.x(n, t));
  EXPECT_EQ(result.count, 0) << "largest difference " << result.worst;
  // The trajectory moved, so equality is not trivial: 0.004 kW in 60 iterations with the
  // default adaptive-sign, whose steps start at dt = 0.003 (accel-sign moved 0.016 kW), about
  // 1e12 times the last bit of these powers.
  EXPECT_GT((sim.x.at(sim.summary.iterations) - sim.x.at(0)).cwiseAbs().maxCoeff(), 1e-3);

  // The committed plan: the simulator's result through the same commit (projected onto the
  // hard limits as pev-sim --day does), and exactly balanced. Not to the bit: pev-grid rebuilds
  // every x from x0 and the cumulative edge counters (which balances by construction, whatever
  // was lost), a different order of additions than the agents' own, so a few entries differ
  // in the last bits (one run: 2 of 864, by 7e-15 kW).
  const PlanResult& plan = r.grid.plan;
  ASSERT_TRUE(plan.committed) << plan.reason;
  AgentMatrix expected = sim.summary.x;
  ProjectOntoHardLimits(h.problem, n, &expected);
  EXPECT_LE((plan.negotiated - sim.summary.x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((plan.x - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE(BalanceOf(h, plan.x), 1e-12);
  EXPECT_TRUE(plan.missing.empty());
  ExpectWithinHardLimits(h, plan.x);

  // pev-benchmark solved the problem rebuilt from the messages alone: the same as Ipopt on the
  // horizon itself; the grid's figures are the shared formulas on it.
  const CentralisedSolution opt = SolveCentralised(h.problem, IpoptOptions{});
  ASSERT_TRUE(opt.ok());
  EXPECT_NEAR(r.benchmark.f_star, opt.f_star, 1e-9 * std::fabs(opt.f_star));
  const nlohmann::json& s = r.grid.stats;
  EXPECT_EQ(s["f_star"].get<double>(), r.benchmark.f_star);
  EXPECT_EQ(s["relative_gap"].get<double>(), RelativeGap(TotalCost(h.problem, plan.x), r.benchmark.f_star));
  EXPECT_EQ(s["negotiated_relative_gap"].get<double>(),
            RelativeGap(TotalCost(h.problem, plan.negotiated), r.benchmark.f_star));
  EXPECT_NEAR(s["negotiated_relative_gap"].get<double>(), RelativeGap(sim.summary.cost, r.benchmark.f_star), 1e-12);
  std::vector<std::vector<double>> x_star;
  for (int i = 0; i <= n; ++i) x_star.emplace_back(r.benchmark.x_star.row(i).data(), r.benchmark.x_star.row(i).data() + T);
  EXPECT_EQ(s["x_gap_inf_kw"].get<double>(), XGapInf(plan.x, x_star));
  EXPECT_EQ(s["negotiated_x_gap_inf_kw"].get<double>(), XGapInf(plan.negotiated, x_star));
  EXPECT_NEAR(s["negotiated_x_gap_inf_kw"].get<double>(), XGapInf(sim.summary.x, x_star), 1e-12);
  EXPECT_EQ(s["epsilon_bound"].get<double>(), sim.summary.epsilon_bound);
  EXPECT_LE(s["balance_error_max"].get<double>(), 1e-12);
  EXPECT_EQ(r.Drops().total(), 0) << nlohmann::json(r.Drops().ToMap(true)).dump();

  // What the services wrote: the plan, the plan in force, each station's applied slot.
  const nlohmann::json plan_json = ReadJson(dir / "out" / "plan.json");
  EXPECT_EQ(plan_json, ReadJson(dir / "state" / "grid.json"));
  EXPECT_TRUE(plan_json["committed"].get<bool>());
  for (const char* name : {"grid.json", "benchmark.json", "station_0.json", "station_7.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / name)) << name;
  EXPECT_EQ(ReadJson(dir / "out" / "grid.json")["exit_code"].get<int>(), 0);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(plan_json["x_kw"][i][0].get<double>(), plan.x(i, 0));
    EXPECT_EQ(r.stations[i].stats["planned_kw"].get<double>(), plan.x(i, 0)) << i;
    EXPECT_EQ(r.stations[i].stats["applied"], "plan");
    const StationState st = LoadStationState((dir / "state").string(), i, fp.sessions, fp.station_specs[i]);
    ASSERT_EQ(st.committed.count(h.horizon_id), 1u) << i;
    EXPECT_EQ(st.committed.at(h.horizon_id).source, "plan");
    EXPECT_EQ(st.plans.at(h.horizon_id).front(), plan.x(i, 0));
  }
  EXPECT_GT(ExpectAppliedIsTheChargerOnThePlan(fp, r, dir / "out", dir / "state"), 0);
}

// Property 2 with the inbox's own seeded loss (NegotiationOptions::loss_probability, what
// --loss sets): 30 % of gradients and fluxes never reach anyone, yet every agent waits for the
// lost ones' repeats (src/fleet/repeat_delay.hpp), so the negotiation runs the loss-free
// trajectory and commits the loss-free plan, exactly balanced and within the hard limits. Not
// to the bit: pev-grid rebuilds the plan from cumulative edge counters (see the test above),
// so the order of additions may differ (one run: 1e-10 kW apart). A fleet that stopped
// repeating would go on at round timeouts with stale neighbours and leave that trajectory.
TEST(FleetInProcess, InboxLossKeepsThePlanExactlyBalancedAndTheLossFreeOne) {
  const fs::path dir = Scratch("inbox_loss");
  const FleetProcess fp = LoadFleet(SmallFleet(60), dir / "clean_state");
  const FleetHorizon& h = fp.horizon;
  const FleetRun clean = RunFleet(fp, dir / "clean", dir / "clean_state");
  ExpectAllOk(clean);
  RunOptions o;
  o.negotiation.loss_probability = 0.3;
  o.negotiation.loss_seed = 11;
  // Long enough that no round goes on at its timeout on a busy machine (which would leave the
  // loss-free trajectory whatever the repeats do): a lost message costs a repeat (a few ms,
  // repeat_delay.hpp), not a timeout.
  o.negotiation.round_timeout_ms = 1000;
  const FleetRun r = RunFleet(fp, dir / "loss", dir / "state", o);
  ExpectAllOk(r);
  const PlanResult& plan = r.grid.plan;
  ASSERT_TRUE(plan.committed) << plan.reason;
  EXPECT_LE(BalanceOf(h, plan.x), 1e-12);
  EXPECT_LE(plan.balance_error_rel, 1e-12);
  ExpectWithinHardLimits(h, plan.x);
  EXPECT_GT(r.Drops().Get(DropReason::kInjectedLoss), 500) << nlohmann::json(r.Drops().ToMap(true)).dump();
  EXPECT_EQ(TimedOutRounds(r), 0);
  EXPECT_EQ(r.grid.negotiation.iterations, clean.grid.negotiation.iterations);
  EXPECT_LE((plan.x - clean.grid.plan.x).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE((plan.negotiated - clean.grid.plan.negotiated).cwiseAbs().maxCoeff(), 1e-9);
  const double gap = r.grid.stats["relative_gap"].get<double>();
  const double clean_gap = clean.grid.stats["relative_gap"].get<double>();
  EXPECT_NEAR(gap, clean_gap, 1e-9);
  EXPECT_GT(ExpectAppliedIsTheChargerOnThePlan(fp, r, dir / "loss", dir / "state"), 0);
}

// Loss on the hub itself, on every negotiation channel: gradients, fluxes, but also the
// stations' allocations and the grid's plan (which --loss never drops). The repeats still
// carry every agent along the loss-free trajectory: each agent's result and the committed plan
// are the simulator's (to 1e-9, as in the test above), and everyone ends with the plan and
// applies it. (At a 10 ms round timeout on a busy machine the plan was 3e-3 to 6e-3 kW away in
// three runs: a round that goes on at its timeout leaves the trajectory. Hence the long
// timeout, and the check that no round timed out.)
TEST(FleetInProcess, HubLossOfGradientsFluxesAllocationsAndPlansStillCommitsTheLossFreePlanEverywhere) {
  const fs::path dir = Scratch("hub_loss");
  const FleetProcess fp = LoadFleet(SmallFleet(60), dir / "state");
  const FleetHorizon& h = fp.horizon;
  const int n = h.stations, T = h.problem.slots;
  RunOptions o;
  o.drop = 0.2;
  o.drop_seed = 5;
  o.drop_channels = fp.channels.gradient + "|" + fp.channels.flux + "|" + fp.channels.allocation + "|" +
                    fp.channels.plan;
  o.negotiation.round_timeout_ms = 1000;  // as in the test above
  const FleetRun r = RunFleet(fp, dir / "out", dir / "state", o);
  ExpectAllOk(r);
  EXPECT_EQ(TimedOutRounds(r), 0);
  EXPECT_GT(r.hub_dropped, 200);
  const PlanResult& plan = r.grid.plan;
  ASSERT_TRUE(plan.committed) << plan.reason;
  EXPECT_LE(BalanceOf(h, plan.x), 1e-12);
  ExpectWithinHardLimits(h, plan.x);
  const Simulated sim = Simulate(h);
  EXPECT_EQ(r.grid.negotiation.iterations, sim.summary.iterations);
  Mismatch result;
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < T; ++t) result.Compare(r.stations[i].negotiation.x[t], sim.summary.x(i, t));
  for (int t = 0; t < T; ++t) result.Compare(r.grid.negotiation.x[t], sim.summary.x(n, t));
  EXPECT_LE(result.worst, 1e-9) << result.count << " entries differ";
  AgentMatrix expected = sim.summary.x;
  ProjectOntoHardLimits(h.problem, n, &expected);
  EXPECT_LE((plan.negotiated - sim.summary.x).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE((plan.x - expected).cwiseAbs().maxCoeff(), 1e-9);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(r.stations[i].stats["applied"], "plan") << i;
    EXPECT_EQ(r.stations[i].stats["planned_kw"].get<double>(), plan.x(i, 0)) << i;
  }
  EXPECT_GT(ExpectAppliedIsTheChargerOnThePlan(fp, r, dir / "out", dir / "state"), 0);
}

// Property 3: a station dies at iteration 20 (as SIGKILL: it writes nothing more). The grid
// commits a balanced plan that hands the dead station's share to the grid agent; the others
// finish; every state file is whole.
TEST(FleetInProcess, CrashedStationNeverLeavesAnUnbalancedPlanOrACorruptState) {
  const fs::path dir = Scratch("crash_station");
  const FleetProcess fp = LoadFleet(SmallFleet(60), dir / "state");
  const FleetHorizon& h = fp.horizon;
  const int dead = 5;
  RunOptions o;
  o.crash_agent = dead;
  o.crash_at_gradient = 21;  // dies instead of publishing gradient(20)
  o.negotiation.round_timeout_ms = 100;
  o.negotiation.dead_after_ms = 1000;
  const FleetRun r = RunFleet(fp, dir / "out", dir / "state", o);
  EXPECT_TRUE(r.errors.empty()) << Describe(r);
  EXPECT_TRUE(r.crashed[dead]);
  for (int i = 0; i < h.stations; ++i) {
    if (i != dead) {
      EXPECT_EQ(r.stations[i].exit, ServiceExit::kOk) << "station " << i << ": " << Describe(r);
    }
  }
  EXPECT_EQ(r.benchmark.exit, ServiceExit::kOk);
  const PlanResult& plan = r.grid.plan;
  const nlohmann::json plan_json = ReadJson(dir / "out" / "plan.json");
  // The dead station's share moves to the grid agent, so the plan always balances and commits
  // (a plan that does not: ServiceExit.TheCommitCheckRefusesAnUnbalancedPlan).
  ASSERT_TRUE(plan.committed) << plan.reason;
  EXPECT_EQ(r.grid.exit, ServiceExit::kOk);
  EXPECT_LE(BalanceOf(h, plan.x), 1e-12);
  EXPECT_EQ(plan.missing, std::vector<int>{dead});
  EXPECT_NE(plan.reason.find("station 5"), std::string::npos) << plan.reason;
  for (int t = 0; t < h.problem.slots; ++t) EXPECT_EQ(plan.x(dead, t), 0.0);
  for (const auto& v : plan_json["x_kw"][dead]) EXPECT_EQ(v.get<double>(), 0.0);
  EXPECT_EQ(plan_json, ReadJson(dir / "state" / "grid.json"));
  EXPECT_GT(r.grid.negotiation.timed_out_rounds, 0) << "the grid waited for the dead station";
  // The dead station wrote nothing; the others their slot; every file is whole.
  EXPECT_FALSE(fs::exists(dir / "state" / "station_5.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "station_5.json"));
  EXPECT_EQ(ExpectValidStateFiles(dir / "state"), h.stations);  // the others and grid.json
}

// The grid dies at iteration 20 of horizon 65, after horizon 64 committed: the stations notice
// the silence, exit kGridSilent (or kNotCommitted), and apply the plan in force (64's row at
// slot 65) as fallback; the plan in force stays as it was.
TEST(FleetInProcess, CrashedGridLeavesThePlanInForceAndStationsFallBackToIt) {
  const fs::path dir = Scratch("crash_grid");
  const fs::path state = dir / "state";
  // idle_stop off: no station of this small fleet takes part in horizon 65, which would end
  // after one iteration, before the grid's crash.
  const std::vector<std::string> sets = SmallFleet(60, {"fleet.warm_max_iterations=60", "fleet.idle_stop=false"});
  const FleetProcess first = LoadFleet(sets, state);
  const int n = first.horizon.stations;
  const int64_t k = first.horizon.horizon_id + 1;
  ExpectAllOk(RunFleet(first, dir / "out_first", state));
  const nlohmann::json in_force = ReadJson(state / "grid.json");
  ASSERT_TRUE(in_force["committed"].get<bool>());

  const FleetProcess fp = LoadFleet(sets, state, k);
  ASSERT_TRUE(fp.horizon.warm_started);
  RunOptions o;
  o.crash_agent = n;
  o.crash_at_gradient = 21;
  o.negotiation.round_timeout_ms = 100;
  o.negotiation.dead_after_ms = 1000;
  o.negotiation.grid_dead_after_ms = 1000;  // the stations' patience with the grid
  o.negotiation.startup_timeout_ms = 3000;  // how long a station waits for the plan at the end
  const FleetRun r = RunFleet(fp, dir / "out", state, o);
  EXPECT_TRUE(r.errors.empty()) << Describe(r);
  EXPECT_TRUE(r.crashed[n]);
  EXPECT_EQ(r.benchmark.exit, ServiceExit::kOk);
  for (int i = 0; i < n; ++i) {
    const StationReport& s = r.stations[i];
    EXPECT_TRUE(s.exit == ServiceExit::kGridSilent || s.exit == ServiceExit::kNotCommitted)
        << "station " << i << " exit " << static_cast<int>(s.exit);
    EXPECT_EQ(s.stats["applied"], "fallback") << i;
    // The plan in force: horizon 64's row, at slot 65.
    EXPECT_EQ(s.stats["planned_kw"].get<double>(), in_force["x_kw"][i][1].get<double>()) << i;
    const StationState st = LoadStationState(state.string(), i, fp.sessions, fp.station_specs[i]);
    ASSERT_EQ(st.committed.count(k), 1u) << i;
    EXPECT_EQ(st.committed.at(k).source, "fallback");
    EXPECT_EQ(st.plans.count(k), 0u) << "nothing was committed for " << k;
    EXPECT_EQ(st.PlanBefore(k).horizon, k - 1);
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "plan.json"));  // the grid died before writing it
  EXPECT_EQ(ReadJson(state / "grid.json"), in_force);
  EXPECT_EQ(ExpectValidStateFiles(state), n + 1);
}

// Property 5: foreign traffic next to the fleet (another fleet, another horizon, an unknown
// sender, a stale iteration, NaN, junk bytes on the gradient and flux channels, a forged plan
// from a station) is dropped, counted by reason, and moves nothing: the clean run's plan.
TEST(FleetInProcess, ForeignTrafficIsDroppedCountedAndMovesNothing) {
  const fs::path dir = Scratch("foreign");
  const FleetProcess fp = LoadFleet(SmallFleet(60), dir / "clean_state");
  const FleetHorizon& h = fp.horizon;
  const int T = h.problem.slots;
  const FleetRun clean = RunFleet(fp, dir / "clean", dir / "clean_state");
  ExpectAllOk(clean);

  // Each well-formed but for the one thing it is to be caught by: lean, as the sender's own
  // would be (its active slots; an unknown sender gets every slot).
  auto forged = [&](int64_t fleet, int64_t horizon, int sender, int iteration) {
    int active = T;
    if (sender >= 0 && sender <= h.stations) {
      active = 0;
      for (int t = 0; t < T; ++t) active += h.problem.IsActive(sender, t) ? 1 : 0;
    }
    pev::gradient_t g{};
    g.header.fleet_id = fleet;
    g.header.horizon_id = horizon;
    g.header.sender_id = sender;
    g.header.iteration = iteration;
    g.header.seq = 0;
    g.slots = T;
    g.num_active = g.num_spread = active;
    g.z.assign(active, 1e3);  // would yank any allocation that accepted it
    g.x.assign(active, 50.0);
    g.spread_hi.assign(active, 0.0);
    g.spread_lo.assign(active, 0.0);
    g.f = 0.0;
    g.finished = 0;
    g.num_echoes = 0;
    return g;
  };
  auto raw = [](Bus& bus, const std::string& channel, const auto& msg) {
    std::vector<uint8_t> buf(msg.getEncodedSize());
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    bus.Publish(channel, buf.data(), buf.size());
  };
  RunOptions o;
  o.intruder = [&](InProcessHub& hub, InProcessBus& bus, const std::atomic<bool>& stop) {
    const FleetChannels& ch = fp.channels;
    int newest = -1, last_burst = -1;
    bus.Subscribe("^" + ch.gradient + "$", [&](const ReceivedMessage& m) {
      pev::gradient_t g;
      if (Decode(m, &g)) newest = std::max<int>(newest, g.header.iteration);
    });
    std::mt19937 rng(5);
    while (!stop) {
      bus.Handle(5);
      const int k = newest;
      if (k <= last_burst) continue;  // one burst per fleet iteration
      last_burst = k;
      raw(bus, ch.gradient, forged(99, h.horizon_id, 3, k));              // another fleet
      raw(bus, ch.gradient, forged(h.fleet_id, h.horizon_id + 1, 3, k));  // another horizon
      raw(bus, ch.gradient, forged(h.fleet_id, h.horizon_id, 999, k));    // unknown sender
      if (k >= 10) raw(bus, ch.gradient, forged(h.fleet_id, h.horizon_id, 3, 1));  // stale
      pev::gradient_t nan = forged(h.fleet_id, h.horizon_id, 7, k + 1);
      nan.f = std::nan("");  // in f: carried whatever station 7's active slots
      for (double& z : nan.z) z = std::nan("");
      raw(bus, ch.gradient, nan);  // non-finite
      std::vector<uint8_t> junk(200 + rng() % 3000);
      for (auto& b : junk) b = static_cast<uint8_t>(rng());
      hub.Inject(ch.gradient, junk.data(), junk.size());  // undecodable, from off the hub
      hub.Inject(ch.flux, junk.data(), junk.size() / 2);
      if (k == 5) {  // a station forging the grid's commit
        pev::plan_t plan{};
        plan.header = forged(h.fleet_id, h.horizon_id, 0, k).header;
        plan.slots = T;
        plan.stations = h.stations;
        plan.x.assign(h.stations, std::vector<double>(T, 11.0));
        plan.s.assign(T, 0.0);
        plan.balance_error_rel = plan.projection_kw = plan.projection_total_kw = 0.0;
        plan.committed = pev::plan_t::COMMITTED;
        plan.reason = "forged";
        raw(bus, ch.plan, plan);
      }
    }
  };
  const FleetRun r = RunFleet(fp, dir / "dirty", dir / "state", o);
  ExpectAllOk(r);
  const DropCounters drops = r.Drops();
  for (DropReason reason : {DropReason::kForeignFleet, DropReason::kForeignHorizon, DropReason::kUnknownSender,
                            DropReason::kStaleIteration, DropReason::kNonFinite, DropReason::kUndecodable})
    EXPECT_GT(drops.Get(reason), 0) << ToString(reason) << " in " << nlohmann::json(drops.ToMap(true)).dump();
  // The forged plan reached every station and the grid, and each dropped it as from an unknown sender.
  for (int i = 0; i < h.stations; ++i) EXPECT_GE(r.stations[i].drops.Get(DropReason::kUnknownSender), 1) << i;
  // Nothing moved: the clean run's plan, bit for bit.
  EXPECT_EQ(ReadJson(dir / "dirty" / "plan.json")["x_kw"], ReadJson(dir / "clean" / "plan.json")["x_kw"]);
  EXPECT_EQ(r.grid.plan.x, clean.grid.plan.x);
  EXPECT_EQ(r.grid.stats["f_final"].get<double>(), clean.grid.stats["f_final"].get<double>());
  EXPECT_EQ(r.grid.stats["iterations"], clean.grid.stats["iterations"]);
  // Counted where the services report them.
  const nlohmann::json grid_out = ReadJson(dir / "dirty" / "grid.json");
  EXPECT_GT(grid_out["messages_dropped"].value("undecodable", 0), 0) << grid_out["messages_dropped"].dump();
}

// Property 4: rerunning horizon k on the same state directory replaces k's entries, never adds
// to them: every state file is the same after the second run.
TEST(FleetInProcess, RerunningHorizonKIsIdempotent) {
  const fs::path dir = Scratch("rerun");
  const fs::path state = dir / "state";
  const std::vector<std::string> sets = SmallFleet(40);
  const FleetRun first = RunFleet(LoadFleet(sets, state), dir / "first", state);
  ExpectAllOk(first);
  std::map<std::string, nlohmann::json> before;
  for (const auto& e : fs::directory_iterator(state)) before[e.path().filename().string()] = ReadJson(e.path());
  const FleetRun second = RunFleet(LoadFleet(sets, state), dir / "second", state);
  ExpectAllOk(second);
  std::map<std::string, nlohmann::json> after;
  for (const auto& e : fs::directory_iterator(state)) after[e.path().filename().string()] = ReadJson(e.path());
  EXPECT_EQ(before.size(), 9u);  // 8 stations and grid.json
  EXPECT_EQ(before, after);
  EXPECT_EQ(after.at("station_3.json")["committed"].size(), 1u);
  EXPECT_EQ(ReadJson(dir / "first" / "plan.json")["x_kw"], ReadJson(dir / "second" / "plan.json")["x_kw"]);
}

// Property 6's node accounting under noise: the balance drifts, the grid stops on
// feasibility_drift and returns the last clean iterate, as the simulator does, and the committed
// plan is balanced (s closes the drift). On 8 stations a 1e-6 tolerance (the process test's,
// on 40) fires at iteration 1; 1e-3 at noise 0.05 lets it run about 300 iterations.
TEST(FleetInProcess, NodeModeUnderNoiseStopsOnDriftWithTheLastCleanIterate) {
  const fs::path dir = Scratch("node");
  const FleetProcess fp = LoadFleet(
      SmallFleet(3000, {"dynamics.mode=node", "termination.drift_tolerance=1e-3", "noise.std=0.05"}), dir / "state");
  const FleetHorizon& h = fp.horizon;
  const int n = h.stations, T = h.problem.slots;
  RunOptions o;
  o.record = true;
  const FleetRun r = RunFleet(fp, dir / "out", dir / "state", o);
  ExpectAllOk(r);
  const nlohmann::json& s = r.grid.stats;
  ASSERT_EQ(s["termination"]["criterion"].get<std::string>(), "feasibility_drift");
  const int stop = s["termination"]["iteration"].get<int>();
  EXPECT_EQ(stop, r.grid.negotiation.iterations - 1);
  EXPECT_GT(stop, 10) << "a stop this early returns (nearly) x0 and checks little";
  // The grid's rule on what was on the bus: within the tolerance up to the returned iterate,
  // beyond it right after.
  const double balance0 = BalanceErrorRel(h.problem, h.x0);
  auto drift = [&](int k) {
    AgentMatrix x(n + 1, T);
    for (int i = 0; i <= n; ++i) {
      const auto& g = r.gradients.at({k, i});
      for (int t = 0; t < T; ++t) x(i, t) = g.x[t];
    }
    return BalanceErrorRel(h.problem, x) - balance0;
  };
  for (int k = 0; k <= stop; ++k) EXPECT_LE(drift(k), 1e-3) << k;
  EXPECT_GT(drift(stop + 1), 1e-3);
  // The same stop and the same iterate as the simulator.
  const Simulated sim = Simulate(h);
  EXPECT_EQ(sim.summary.criterion, TerminationCriterion::kFeasibilityDrift);
  EXPECT_EQ(sim.summary.result_iteration, stop);
  Mismatch result;
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < T; ++t) result.Compare(r.stations[i].negotiation.x[t], sim.summary.x(i, t));
  for (int t = 0; t < T; ++t) result.Compare(r.grid.negotiation.x[t], sim.summary.x(n, t));
  EXPECT_EQ(result.count, 0) << "largest difference " << result.worst;
  ASSERT_TRUE(r.grid.plan.committed) << r.grid.plan.reason;
  EXPECT_LE(BalanceOf(h, r.grid.plan.x), 1e-12);
  EXPECT_LE(s["balance_error_max"].get<double>(), 1e-9);
}

}  // namespace
}  // namespace pevsched::in_process_test
