// The fleet's required properties (docs/design.md §6.7), each on the real udpm bus between real
// processes started from the shell, one port per test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <tuple>

#include "support/applied_power.hpp"
#include "support/fleet_harness.hpp"

namespace pevsched::fleet_test {
namespace {

// " --set a=b --set c=d" as LoadFleetProcess's overrides {"a=b", "c=d"}.
std::vector<std::string> Overrides(const std::string& sets) {
  std::vector<std::string> out;
  std::istringstream in(sets);
  for (std::string word; in >> word;)
    if (word != "--set") out.push_back(word);
  return out;
}

void ExpectFleetEqualsSimulator(const std::string& name, int port, const std::string& dynamics_sets,
                                const std::string& round_timeout = " --round-timeout-ms 20000") {
  const fs::path dir = Scratch(name);
  const int iterations = 150;
  const ShellRun fleet = RunHorizon(dir / "fleet", port, CommonSets(iterations) + dynamics_sets + round_timeout);
  ASSERT_EQ(fleet.code, 0) << fleet.output;
  const ShellRun sim = Shell(BinDir() + "/pev-sim --config " + SourceDir() + "/config/fleet.yaml --out " +
                        (dir / "sim").string() + " --no-plots" + CommonSets(iterations) + dynamics_sets);
  ASSERT_EQ(sim.code, 0) << sim.output;

  const nlohmann::json summary = ReadJson(dir / "fleet" / "summary.json");
  const nlohmann::json sim_summary = ReadJson(dir / "sim" / "summary.json");
  const TrajectoryDistance d = FleetAgainstSim(summary, dir / "sim");
  ASSERT_EQ(d.iterations, static_cast<size_t>(iterations + 1)) << "the log must hold every iteration";
  EXPECT_LE(d.cost_rel, 1e-9);
  EXPECT_LE(d.state_kw, 1e-9);
  // The trajectory moved, so equality is not trivial (the fill start begins near F*, so look
  // at the states rather than the cost). With the exact limits of config/fleet.yaml it moves
  // 0.014 kW in these 150 iterations (0.05 and more with the soft ones): still seven orders above
  // the 1e-9 it is compared to.
  EXPECT_GT(d.moved_kw, 1e-3);

  // pev-benchmark solved the same problem pev-sim's Ipopt did, from the messages alone.
  EXPECT_NEAR(summary["f_star"].get<double>(), sim_summary["f_star"].get<double>(),
              1e-6 * std::fabs(sim_summary["f_star"].get<double>()));
  // And the fleet ends exactly as far from it as the simulator measured.
  EXPECT_NEAR(summary["negotiated_x_gap_inf_kw"].get<double>(), sim_summary["runs"][0]["x_gap_inf"].get<double>(), 1e-6);
  EXPECT_LE(summary["balance_error_max"].get<double>(), 1e-9);
  EXPECT_EQ(summary["messages_dropped"].size(), 0u) << summary["messages_dropped"].dump();
  // No round went on at its timeout: every edge was present in every iteration.
  EXPECT_EQ(summary["timed_out_rounds"].get<int64_t>(), 0);
  // Every station applied the charger on the committed plan's x(i, 0): the sessions and specs
  // from the same config, loaded here.
  const fs::path state = dir / "fleet" / "state";
  const FleetProcess fp = LoadFleetProcess(SourceDir() + "/config/fleet.yaml",
                                           Overrides(CommonSets(iterations) + dynamics_sets), -1, state.string());
  EXPECT_GT(pevsched::testing::ExpectAppliedIsTheChargerOnThePlan(fp, ReadJson(dir / "fleet" / "plan.json"), state), 0);
}

TEST(FleetProperty1, NoLossFleetEqualsSimulatorAndEndsNearTheBenchmark) {
  ExpectFleetEqualsSimulator("same_as_sim", 21100, "");
}

// At the default round timeout (2 s), as users run it: a slow round would drop an edge and
// leave the simulator's trajectory, which this would show.
TEST(FleetProperty1, AtTheDefaultRoundTimeoutFleetEqualsSimulator) {
  ExpectFleetEqualsSimulator("same_as_sim_default_timeout", 22000, "", "");
}

// The same for adaptive-sign: the edge's owner holds the step, so the fleet needs no extra
// messages and still reproduces the simulator.
TEST(FleetProperty1, AdaptiveSignFleetEqualsSimulator) {
  ExpectFleetEqualsSimulator("same_as_sim_adaptive", 21900,
                             " --set dynamics.dynamics=adaptive-sign --set dynamics.step_min=1e-3"
                             " --set dynamics.step_max=1 --set dynamics.step_grow=1.5");
}

// The committed plan's Σ x_i + s against P, relative to max(max |P|, 1), recomputed from
// plan.json, independently of the grid.
double PlanBalance(const nlohmann::json& plan) {
  const auto& x = plan["x_kw"];
  const auto& P = plan["available_kw"];
  const auto& sv = plan["s_kw"];
  double worst = 0.0, scale = 1.0;
  for (size_t t = 0; t < P.size(); ++t) {
    double sum = sv[t].get<double>();
    for (const auto& row : x) sum += row[t].get<double>();
    worst = std::max(worst, std::fabs(sum - P[t].get<double>()));
    scale = std::max(scale, std::fabs(P[t].get<double>()));
  }
  return worst / scale;
}

// Property 2 at the default round timeout, as users run it: 10 % and 30 % of the gradients and
// fluxes lost at every receiver, each copy drawn anew. Repeats deliver what was lost, so the
// horizon runs its whole budget, nobody thinks the grid dead, and the committed plan is exactly
// balanced, within the hard limits and near the loss-free gap of the same budget (one run at
// 3000 iterations: the same gap as loss-free at both levels).
TEST(FleetProperty2, LossAtTheDefaultRoundTimeoutRunsTheBudgetBalancedNearTheLossFreeGap) {
  const fs::path dir = Scratch("loss");
  const int budget = 150;
  const ShellRun clean = RunHorizon(dir / "clean", 23100, CommonSets(budget));
  ASSERT_EQ(clean.code, 0) << clean.output;
  const nlohmann::json clean_summary = ReadJson(dir / "clean" / "summary.json");
  EXPECT_EQ(clean_summary["timed_out_rounds"].get<int64_t>(), 0);
  const double clean_gap = std::fabs(clean_summary["relative_gap"].get<double>());
  for (const auto& [loss, port, factor] : {std::tuple{"0.1", 23200, 2.0}, std::tuple{"0.3", 21200, 5.0}}) {
    SCOPED_TRACE(std::string("loss ") + loss);
    const fs::path out = dir / loss;
    const ShellRun fleet = RunHorizon(out, port, CommonSets(budget) + " --loss " + loss + " --loss-seed 11");
    ASSERT_EQ(fleet.code, 0) << fleet.output;
    const nlohmann::json s = ReadJson(out / "summary.json");
    EXPECT_TRUE(s["committed"].get<bool>());
    EXPECT_EQ(s["iterations"].get<int>(), budget);
    EXPECT_EQ(s["termination"]["criterion"].get<std::string>(), "iteration_budget");
    ExpectNobodyCalledTheGridSilent(out, s);
    EXPECT_GT(s["messages_dropped"]["injected_loss"].get<int64_t>(), 1000);
    EXPECT_LE(s["balance_error_max"].get<double>(), 1e-9);
    const nlohmann::json plan = ReadJson(out / "plan.json");
    EXPECT_LE(PlanBalance(plan), 1e-9);
    // The hard limits hold in every slot of the committed plan under noise and loss: the
    // feeder cap (s >= 0 in capacity mode) and every station's box.
    ExpectWithinHardLimits(plan);
    EXPECT_LE(std::fabs(s["relative_gap"].get<double>()), factor * clean_gap) << "loss-free gap " << clean_gap;
  }
}

// A station SIGKILLed mid-negotiation: the grid waits for it until it is silent (rounds time
// out meanwhile), then commits without it, exactly balanced, its share on s; the launcher exits
// with the grid's 0. (A kill inside the state-write window: FleetProperty4.)
TEST(FleetProperty3, KilledStationNeverLeavesAnUnbalancedPlan) {
  const fs::path dir = Scratch("kill");
  const ShellRun fleet = RunHorizon(dir, 21300, CommonSets(400) + " --round-timeout-ms 200 --kill-station 5 --kill-after-s 3");
  EXPECT_EQ(fleet.code, 0) << fleet.output;
  const nlohmann::json s = ReadJson(dir / "summary.json");
  EXPECT_EQ(s["exit_codes"]["station_5"].get<int>(), 137) << fleet.output;  // SIGKILL
  ASSERT_TRUE(s["committed"].get<bool>()) << s["reason"];
  EXPECT_LE(s["balance_error_max"].get<double>(), 1e-9);
  EXPECT_NE(s["reason"].get<std::string>().find("station 5"), std::string::npos) << s["reason"];
  EXPECT_EQ(s["missing_stations"], nlohmann::json::array({5}));
  const nlohmann::json plan = ReadJson(dir / "plan.json");
  EXPECT_LE(PlanBalance(plan), 1e-9);
  for (const auto& v : plan["x_kw"][5]) EXPECT_EQ(v.get<double>(), 0.0);
  // Its neighbours waited for it, round after round, until they judged it silent.
  EXPECT_GT(s["timed_out_rounds"].get<int64_t>(), 0);
  // The others finished.
  for (const auto& [name, code] : s["exit_codes"].items()) {
    if (name != "station_5") {
      EXPECT_EQ(code.get<int>(), 0) << name;
    }
  }
  // Every state file that exists is complete JSON; the key directory is no state file.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir / "state")) {
    if (entry.path().filename() == "keys") continue;
    ++files;
    EXPECT_NO_THROW(ReadJson(entry.path())) << entry.path();
  }
  EXPECT_EQ(files, 40);  // 39 stations + grid.json: station 5 died before it had a plan to apply
}

// The grid SIGKILLed mid-horizon: run_horizon.sh exits with the grid's status as the shell
// reports it, 137 (128 + SIGKILL), as docs/fleet.md "Fleet (one horizon over LCM)" says; the stations, which really lost the
// grid, say so (5), and nothing was committed.
TEST(FleetProperty3, KilledGridIsTheLaunchersExitCode) {
  const fs::path dir = Scratch("kill_grid");
  const ShellRun fleet = RunHorizon(dir, 23400, CommonSets(100000) + " --round-timeout-ms 200 --kill-station grid --kill-after-s 5");
  EXPECT_EQ(fleet.code, 137) << fleet.output;
  const nlohmann::json s = ReadJson(dir / "summary.json");
  EXPECT_EQ(s["exit_codes"]["grid"].get<int>(), 137);
  EXPECT_TRUE(s["committed"].is_null());  // the grid wrote nothing
  for (const auto& [name, code] : s["exit_codes"].items())
    if (name.rfind("station_", 0) == 0) {
      EXPECT_EQ(code.get<int>(), 5) << name;
    }
  EXPECT_FALSE(fs::exists(dir / "state" / "grid.json"));
}

// Property 7: a station frozen for 10 s (SIGSTOP, then SIGCONT) mid-horizon. It notices that
// it was not listening, so it never takes its own stop for the grid's silence, and it catches
// up with the grid; nobody else calls the grid silent either; the plan commits exactly
// balanced, with the station rejoined (its allocation in) or cleanly absent (its share on s).
TEST(FleetProperty7, StoppedStationRejoinsOrIsAbsentAndNobodyCallsTheGridSilent) {
  const fs::path dir = Scratch("stopped");
  const int stopped = 7;
  const ShellRun fleet = RunHorizon(dir, 23300, CommonSets(1000) + " --pause-station " + std::to_string(stopped) +
                                                    " --pause-after-s 3 --pause-for-s 10");
  ASSERT_EQ(fleet.code, 0) << fleet.output;
  const nlohmann::json s = ReadJson(dir / "summary.json");
  ASSERT_TRUE(s["committed"].get<bool>()) << s["reason"];
  EXPECT_LE(s["balance_error_max"].get<double>(), 1e-9);
  const nlohmann::json plan = ReadJson(dir / "plan.json");
  EXPECT_LE(PlanBalance(plan), 1e-9);
  ExpectNobodyCalledTheGridSilent(dir, s);
  const std::string name = "station_" + std::to_string(stopped);
  for (const auto& [who, code] : s["exit_codes"].items())
    if (who != name) {
      EXPECT_EQ(code.get<int>(), 0) << who;
    }
  const int code = s["exit_codes"][name].get<int>();
  const nlohmann::json st = ReadJson(dir / ("station_" + std::to_string(stopped) + ".json"));
  EXPECT_GE(st["stalls"].get<int>(), 1) << "it did not notice its own stop";
  const std::vector<int> missing = s["missing_stations"].get<std::vector<int>>();
  if (std::find(missing.begin(), missing.end(), stopped) == missing.end()) {
    EXPECT_GT(st["skipped_iterations"].get<int64_t>(), 0) << "rejoined without catching up?";
    EXPECT_EQ(code, 0);
  } else {  // absent: it applied the plan, or heard none (4, the plan in force)
    for (const auto& v : plan["x_kw"][stopped]) EXPECT_EQ(v.get<double>(), 0.0);
    EXPECT_TRUE(code == 0 || code == 4) << code;
  }
}

// Horizon k run twice on one state directory, the second time with station 5 SIGKILLed the
// moment its temp state file appears, i.e. inside the write window (temp file, fsync, rename).
// The rerun replaces k's entries, never adds; and the killed station's state file is still
// complete and the same as after the first run (a rerun writes the same entry), whether the
// kill landed before the rename or, if the write was quicker than the killer, after it.
TEST(FleetProperty4, RerunningHorizonKIsIdempotentAndAKillWhileWritingCorruptsNoState) {
  const fs::path dir = Scratch("rerun");
  const fs::path state = dir / "state";
  const std::string extra = CommonSets(120) + " --state " + state.string() + " --round-timeout-ms 20000";
  ASSERT_EQ(RunHorizon(dir / "first", 21400, extra).code, 0);
  const nlohmann::json first = ReadJson(state / "station_3.json");
  const nlohmann::json first5 = ReadJson(state / "station_5.json");
  const nlohmann::json plan1 = ReadJson(dir / "first" / "plan.json");
  const ShellRun rerun = RunHorizon(dir / "second", 21500, extra + " --kill-station 5 --kill-when '" +
                                                                state.string() + "/station_5.json.tmp-*'");
  EXPECT_EQ(rerun.code, 0) << rerun.output;  // the grid's: it committed before anyone wrote
  const nlohmann::json s = ReadJson(dir / "second" / "summary.json");
  EXPECT_TRUE(s["committed"].get<bool>());
  EXPECT_EQ(s["timed_out_rounds"].get<int64_t>(), 0);
  const int code5 = s["exit_codes"]["station_5"].get<int>();
  EXPECT_TRUE(code5 == 137 || code5 == 0) << code5;
  const nlohmann::json second = ReadJson(state / "station_3.json");
  const nlohmann::json plan2 = ReadJson(dir / "second" / "plan.json");
  EXPECT_EQ(first, second);  // the same entry for k, not a second one, not a doubled energy
  EXPECT_EQ(first["committed"].size(), 1u);
  EXPECT_EQ(plan1["x_kw"], plan2["x_kw"]);
  nlohmann::json second5;
  ASSERT_NO_THROW(second5 = ReadJson(state / "station_5.json"));
  EXPECT_EQ(second5, first5);
  // A temp file left behind shows the kill landed between open and rename (readers ignore it).
  bool inside = false;
  for (const auto& entry : fs::directory_iterator(state))
    inside |= entry.path().filename().string().rfind("station_5.json.tmp-", 0) == 0;
  std::cout << "station 5: exit " << code5 << (inside ? ", killed inside the write window\n" : "\n");
}

TEST(FleetProperty6, NodeModeUnderNoiseHoldsBalanceUntilDriftTerminates) {
  const fs::path dir = Scratch("node");
  const ShellRun fleet = RunHorizon(dir, 21600, CommonSets(3000) +
                                   " --set dynamics.mode=node --set termination.drift_tolerance=1e-6"
                                   " --set noise.std=0.05 --round-timeout-ms 20000");
  ASSERT_EQ(fleet.code, 0) << fleet.output;
  const nlohmann::json s = ReadJson(dir / "summary.json");
  ASSERT_EQ(s["termination"]["criterion"].get<std::string>(), "feasibility_drift");
  const int stop = s["termination"]["iteration"].get<int>();
  const int agents = s["stations"].get<int>() + 1;
  const auto gradients = GradientsInLog(s["log"].get<std::string>());
  const nlohmann::json plan = ReadJson(dir / "plan.json");
  const auto& P = plan["available_kw"];
  // Balance from the logged states: exact up to the returned iterate, lost right after it;
  // relative to max(max |P|, 1), as the drift criterion measures it (BalanceErrorRel).
  double scale = 1.0;
  for (const auto& p : P) scale = std::max(scale, std::fabs(p.get<double>()));
  auto balance = [&](int k) {
    double worst = 0.0;
    for (size_t t = 0; t < P.size(); ++t) {
      double sum = -P[t].get<double>();
      for (int i = 0; i < agents; ++i) sum += gradients.at({k, i}).x[t];
      worst = std::max(worst, std::fabs(sum));
    }
    return worst / scale;
  };
  for (int k = 0; k <= stop; ++k) EXPECT_LE(balance(k), 1e-6 + 1e-12) << k;
  EXPECT_GT(balance(stop + 1), 1e-6);
  EXPECT_LE(s["balance_error_max"].get<double>(), 1e-9);  // the committed plan is balanced
}

}  // namespace
}  // namespace pevsched::fleet_test
