// A short day (8 stations, 12 horizons, T = 16) through the real fleet, started from the shell
// once per horizon by tools/run_day.sh on the udpm bus. Everything is checked against the
// scenario file and the state files the stations wrote, not against pev-day's own numbers:
// the physics of every committed slot, the energy accounting, the balance of every committed
// plan, and that a day killed mid-horizon and restarted ends exactly as an uninterrupted one.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <thread>

#include <gtest/gtest.h>

#include "day/day_harness.hpp"
#include "support/process.hpp"

namespace pevsched::fleet_test {
namespace {

constexpr int kStations = 8, kFrom = 68, kTo = 79;  // 17:00 to 20:00 on the default fleet's Monday
constexpr int kIterations = 300;
const std::string kDaySets = " --set termination.max_iterations=" + std::to_string(kIterations) + " --set dynamics.dt=0.01";

// The shared scenario: sessions for 8 stations from the default fleet's sampler.
const fs::path& Scenario() {
  static const fs::path path = [] {
    const fs::path p = Scratch("day_scenario") / "sessions.csv";
    const ShellRun r = Shell(BinDir() + "/pev-scenario --config " + SourceDir() + "/config/fleet.yaml --out " +
                             p.string() + " --set fleet.stations=8");
    EXPECT_EQ(r.code, 0) << r.output;
    return p;
  }();
  return path;
}

std::string BinEnv() { return "PEV_BIN_DIR=" + BinDir() + " "; }

std::string DayCommand(const fs::path& out, int port) {
  return BinEnv() + SourceDir() + "/tools/run_day.sh --config " + SourceDir() +
         "/config/fleet.yaml --from " + std::to_string(kFrom) + " --to " + std::to_string(kTo) + " --out " +
         out.string() + " --port " + std::to_string(port) +
         " --round-timeout-ms 20000 --timeout-s " + pevsched::testing::ScaledSeconds(120) + " --no-plots --keep-logs all --log full" +
         " --set fleet.stations=8 --set fleet.slots=16 --set fleet.sessions_file=" + Scenario().string() +
         kDaySets;
}

// One uninterrupted day, shared by the tests below.
const fs::path& Uninterrupted() {
  static const fs::path dir = [] {
    const fs::path d = Scratch("day_uninterrupted");
    const ShellRun r = Shell(DayCommand(d, 28100));
    EXPECT_EQ(r.code, 0) << r.output;
    return d;
  }();
  return dir;
}

// Each slot applied is the charger on the committed plan's x(i, 0) (horizon k's plan.json),
// recomputed by hand from the scenario and the energy the state file says the EV got before.
TEST(RunDay, EveryCommittedSlotIsTheChargerOnThePlanAndObeysTheStay) {
  const std::vector<Ev> evs = ReadScenario(Scenario());
  int charging_slots = 0, clipped_slots = 0;
  for (int i = 0; i < kStations; ++i) {
    const nlohmann::json st = ReadJson(Uninterrupted() / "state" / ("station_" + std::to_string(i) + ".json"));
    ASSERT_EQ(st["committed"].size(), static_cast<size_t>(kTo - kFrom + 1)) << "station " << i;
    for (const auto& [key, c] : st["committed"].items()) {
      const int64_t k = std::stoll(key);
      const int j = PluggedAt(evs, i, k);
      const double p = c["power_kw"].get<double>(), e = c["energy_kwh"].get<double>();
      EXPECT_EQ(c["session"].get<int>(), j) << "station " << i << " slot " << k;
      EXPECT_EQ(c["source"].get<std::string>(), "plan");
      const nlohmann::json plan = ReadJson(Uninterrupted() / "horizons" / key / "plan.json");
      const double planned = plan["x_kw"][i][0].get<double>();
      const double expected = HandAppliedKw(evs, st, i, k, planned);
      EXPECT_NEAR(p, expected, 1e-12) << "station " << i << " slot " << k << " planned " << planned;
      EXPECT_NEAR(e, 0.95 * 0.25 * p, 1e-12);
      if (j < 0) {
        EXPECT_EQ(p, 0.0) << "charging while unplugged: station " << i << " slot " << k;
        continue;
      }
      charging_slots += p > 0.1 ? 1 : 0;
      clipped_slots += expected < planned - 1e-9 ? 1 : 0;
    }
  }
  EXPECT_GT(charging_slots, 5) << "a day that charges (almost) nothing tests nothing";
  std::cout << "[run_day] " << charging_slots << " slots charging, " << clipped_slots << " clipped below the plan\n";
}

TEST(RunDay, EnergyAccountingClosesForDepartedEvs) {
  const std::vector<Ev> evs = ReadScenario(Scenario());
  std::vector<double> got(evs.size(), 0.0);
  for (int i = 0; i < kStations; ++i) {
    const nlohmann::json st = ReadJson(Uninterrupted() / "state" / ("station_" + std::to_string(i) + ".json"));
    for (const auto& [key, c] : st["committed"].items())
      if (c["session"].get<int>() >= 0) got[c["session"].get<int>()] += c["energy_kwh"].get<double>();
  }
  double requested = 0.0, delivered = 0.0;
  for (size_t j = 0; j < evs.size(); ++j) {
    EXPECT_LE(got[j], evs[j].energy_kwh + 1e-9) << "session " << j << " got more than it asked for";
    if (evs[j].departure > kFrom && evs[j].arrival <= kTo && evs[j].departure <= kTo + 1) {
      requested += evs[j].energy_kwh;
      delivered += got[j];
    }
  }
  ASSERT_GT(requested, 0.0);
  const nlohmann::json s = ReadJson(Uninterrupted() / "summary.json");
  EXPECT_NEAR(s["energy_requested_kwh"].get<double>(), requested, 1e-9);
  EXPECT_NEAR(s["energy_delivered_kwh"].get<double>(), delivered, 1e-9);
  EXPECT_NEAR(s["energy_delivered_kwh"].get<double>() + s["unmet_energy_kwh"].get<double>(), requested, 1e-9);
  EXPECT_EQ(s["horizons"].get<int>(), kTo - kFrom + 1);
  EXPECT_EQ(s["horizons_committed"].get<int>(), kTo - kFrom + 1);
  // The offline optimum is a lower bound of the fleet's day cost.
  EXPECT_GE(s["cost_ratio_vs_offline"].get<double>(), 1.0 - 1e-6);
}

// A CSV file as rows of named fields (a naive parse: no quoting in these files).
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> names;
  std::vector<std::map<std::string, std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    if (names.empty()) {
      names = f;
      continue;
    }
    std::map<std::string, std::string> row;
    for (size_t c = 0; c < names.size(); ++c) row[names[c]] = c < f.size() ? f[c] : "";
    rows.push_back(row);
  }
  return rows;
}

// pev-day's KPIs recomputed here from what the stations applied (their state files), the prices
// and P(t) in day.csv and the tariff cycle docs/config.md "config/fleet.yaml keys" states (`station.tariff`: a list cycled
// over the stations): energy cost, energy drawn, peak and capacity violation; and sessions.csv's
// delivered energy against the state files. day.csv prints 6 digits, hence the tolerances.
TEST(RunDay, KpisAgreeWithAnIndependentComputationFromTheDaysFiles) {
  const std::vector<std::string> tariff_cycle = {"nl_day_ahead", "sce_tou_ev_4", "sce_tou_ev_8", "pge_a10"};
  const auto day = ReadCsv(Uninterrupted() / "day.csv");
  ASSERT_EQ(day.size(), static_cast<size_t>(kTo - kFrom + 1));
  std::map<int64_t, std::vector<double>> power;  // slot -> per station, as applied
  std::map<int, double> delivered;                // session -> energy
  for (int i = 0; i < kStations; ++i) {
    const nlohmann::json st = ReadJson(Uninterrupted() / "state" / ("station_" + std::to_string(i) + ".json"));
    for (const auto& [key, c] : st["committed"].items()) {
      power[std::stoll(key)].resize(kStations, 0.0);
      power[std::stoll(key)][i] = c["power_kw"].get<double>();
      if (c["session"].get<int>() >= 0) delivered[c["session"].get<int>()] += c["energy_kwh"].get<double>();
    }
  }
  double cost = 0.0, drawn = 0.0, peak = 0.0, violation = 0.0;
  for (const auto& row : day) {
    const int64_t k = std::stoll(row.at("slot"));
    ASSERT_EQ(power.count(k), 1u) << k;
    double fleet = 0.0;
    for (int i = 0; i < kStations; ++i) {
      const double p = power[k][i];
      fleet += p;
      cost += std::stod(row.at("price_" + tariff_cycle[i % tariff_cycle.size()] + "_per_kwh")) * 0.25 * p;
      drawn += 0.25 * p;
    }
    EXPECT_NEAR(std::stod(row.at("fleet_kw")), fleet, 1e-9 + 1e-5 * fleet) << k;
    peak = std::max(peak, fleet);
    violation += std::max(fleet - std::stod(row.at("available_kw")), 0.0);
  }
  ASSERT_GT(drawn, 1.0) << "a day that draws nothing tests nothing";
  const nlohmann::json s = ReadJson(Uninterrupted() / "summary.json");
  EXPECT_NEAR(s["energy_cost_eur"].get<double>(), cost, 1e-5 * cost);
  EXPECT_NEAR(s["energy_drawn_kwh"].get<double>(), drawn, 1e-9 * drawn);
  EXPECT_NEAR(s["peak_kw"].get<double>(), peak, 1e-9 * peak);
  EXPECT_NEAR(s["capacity_violation_kw_slots"].get<double>(), violation, 1e-4 + 1e-5 * violation);
  const auto sessions = ReadCsv(Uninterrupted() / "sessions.csv");
  ASSERT_FALSE(sessions.empty());
  for (const auto& row : sessions) {
    const int j = std::stoi(row.at("session"));
    const double got = delivered.count(j) ? delivered[j] : 0.0;
    EXPECT_NEAR(std::stod(row.at("delivered_kwh")), got, 1e-9 + 1e-5 * got) << "session " << j;
  }
}

// A day in which no horizon commits (every fleet killed at a 1 s timeout, long before its
// 100000-iteration budget): pev-day still writes the report (slots on fallback or missing),
// then exits 3, and so does run_day.sh (docs/day.md "A day of charging"). --keep-logs none keeps no
// horizon's LCM log.
TEST(RunDay, ADayWhoseHorizonsAllFailExitsThree) {
  const fs::path dir = Scratch("day_all_failed");
  const ShellRun r = Shell(BinEnv() + SourceDir() + "/tools/run_day.sh --config " + SourceDir() +
                           "/config/fleet.yaml --from " + std::to_string(kFrom) + " --to " + std::to_string(kFrom + 1) +
                           " --out " + dir.string() + " --port 25100 --timeout-s 1 --no-plots --no-baselines --keep-logs none" +
                           " --set fleet.stations=8 --set fleet.slots=16 --set fleet.sessions_file=" + Scenario().string() +
                           " --set termination.max_iterations=100000" +
                           // No EV is plugged in at kFrom: fleet.idle_stop would commit it after one iteration.
                           " --set fleet.idle_stop=false");
  EXPECT_EQ(r.code, 3) << r.output;
  const nlohmann::json s = ReadJson(dir / "summary.json");
  EXPECT_EQ(s["horizons"].get<int>(), 2);
  EXPECT_EQ(s["horizons_committed"].get<int>(), 0);
  EXPECT_EQ(s["station_slots_from_plan"].get<int>(), 0);
  for (int k = kFrom; k <= kFrom + 1; ++k) {
    const nlohmann::json h = ReadJson(dir / "horizons" / std::to_string(k) / "summary.json");
    EXPECT_EQ(h["exit_codes"]["grid"].get<int>(), 124) << "horizon " << k << " was meant to be killed at the timeout";
    for (const auto& entry : fs::directory_iterator(dir / "horizons" / std::to_string(k)))
      EXPECT_NE(entry.path().extension(), ".lcmlog") << entry.path();
  }
}

TEST(RunDay, EveryCommittedPlanBalances) {
  for (int k = kFrom; k <= kTo; ++k) {
    const nlohmann::json plan = ReadJson(Uninterrupted() / "horizons" / std::to_string(k) / "plan.json");
    EXPECT_TRUE(plan["committed"].get<bool>()) << "horizon " << k;
    EXPECT_LE(PlanBalanceError(plan), 1e-9) << "horizon " << k;
  }
}

TEST(RunDay, KilledMidHorizonAndRestartedEndsAsTheUninterruptedDay) {
  const fs::path dir = Scratch("day_killed");
  const std::string cmd = DayCommand(dir, 28200);
  // Its own process group: the kill takes the driver and the whole fleet.
  const pid_t pid = pevsched::testing::StartShell(cmd, /*own_group=*/true);
  // Kill as soon as horizon kFrom + 5 has a station done and the rest may still be running.
  const int victim = kFrom + 5;
  const fs::path mark = dir / "horizons" / std::to_string(victim) / "station_0.json";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (!fs::exists(mark) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(mark));
  kill(-pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const nlohmann::json progress = ReadJson(dir / "state" / "day.json");
  EXPECT_EQ(progress["next_slot"].get<int>(), victim) << "the kill was meant to land inside horizon " << victim;

  const ShellRun rerun = Shell(cmd);
  ASSERT_EQ(rerun.code, 0) << rerun.output;
  for (int i = 0; i < kStations; ++i) {
    const std::string name = "station_" + std::to_string(i) + ".json";
    const nlohmann::json a = ReadJson(Uninterrupted() / "state" / name), b = ReadJson(dir / "state" / name);
    ASSERT_EQ(a["committed"].size(), b["committed"].size()) << name;
    for (const auto& [k, c] : a["committed"].items()) {
      EXPECT_EQ(c["session"], b["committed"][k]["session"]) << name << " slot " << k;
      EXPECT_NEAR(c["power_kw"].get<double>(), b["committed"][k]["power_kw"].get<double>(), 1e-9) << name << " slot " << k;
      EXPECT_NEAR(c["energy_kwh"].get<double>(), b["committed"][k]["energy_kwh"].get<double>(), 1e-9) << name;
    }
  }
  const nlohmann::json sa = ReadJson(Uninterrupted() / "summary.json"), sb = ReadJson(dir / "summary.json");
  for (const char* key : {"energy_delivered_kwh", "unmet_energy_kwh", "energy_cost_eur", "day_cost_eur", "peak_kw"})
    EXPECT_NEAR(sa[key].get<double>(), sb[key].get<double>(), 1e-9) << key;
}

// The day's last horizon starts warm from the plan before it; pev-sim, given the day's state
// directory, builds the same horizon and runs the same trajectory as the fleet did.
TEST(RunDay, AWarmStartedHorizonOfTheDayEqualsTheSimulatorOnItsState) {
  const fs::path log = Uninterrupted() / "horizons" / std::to_string(kTo) / ("horizon_" + std::to_string(kTo) + ".lcmlog");
  const SimComparison c = CompareHorizonWithSim(Uninterrupted() / "state", log, kTo, kStations,
                                                " --set fleet.stations=8 --set fleet.slots=16 --set fleet.sessions_file=" +
                                                    Scenario().string() + kDaySets,
                                                Scratch("day_sim"));
  ASSERT_EQ(c.iterations_fleet, kIterations + 1);
  EXPECT_LE(c.worst_cost, 1e-9);
  EXPECT_LE(c.worst_state, 1e-9);
  // The start was warm: some station began the horizon at the previous plan's power, not 0.
  EXPECT_GT(c.warm_start_kw, 0.1);
}

// The horizons of [from, to] whose LCM log run_day.sh kept.
std::vector<int> KeptLogs(const fs::path& dir, int from, int to) {
  std::vector<int> kept;
  for (int k = from; k <= to; ++k)
    if (fs::exists(dir / "horizons" / std::to_string(k) / ("horizon_" + std::to_string(k) + ".lcmlog"))) kept.push_back(k);
  return kept;
}

// The first horizon of [from, to] whose committed plan.json gives a station power in slot 0
// (the slot it commits), and that station; -1 for none.
std::pair<int, int> FirstCharging(const fs::path& dir, int from, int to) {
  for (int k = from; k <= to; ++k) {
    const nlohmann::json plan = ReadJson(dir / "horizons" / std::to_string(k) / "plan.json");
    if (!plan.value("committed", false)) continue;
    for (size_t i = 0; i < plan["x_kw"].size(); ++i)
      if (plan["x_kw"][i][0].get<double>() > 1e-3) return {k, static_cast<int>(i)};
  }
  return {-1, -1};
}

// --keep-logs first: exactly one log is kept, of the first horizon in which an EV charges
// (read here from the plan.json files), or of the day's first horizon if none charges.
void ExpectKeptLogIsTheFirstCharging(const fs::path& dir, int from, int to) {
  const auto [k, station] = FirstCharging(dir, from, to);
  EXPECT_EQ(KeptLogs(dir, from, to), std::vector<int>{k >= 0 ? k : from});
  std::ifstream kept(dir / "horizons" / "kept_log");
  std::string line;
  std::getline(kept, line);
  EXPECT_EQ(line, k >= 0 ? std::to_string(k) + " charging " + std::to_string(station) : std::to_string(from) + " first");
}

// Nobody is plugged in for the day's first two horizons; at k0 + 2 an EV arrives that must charge
// at once (10 kWh in its 4 slots at 11 kW): its horizon's log is the one kept, not k0's, whose
// gap plots would be of a fleet with nothing to negotiate.
TEST(RunDay, KeepsTheLogOfTheFirstHorizonInWhichAnEvCharges) {
  const fs::path dir = Scratch("day_kept_log");
  const fs::path sessions = dir / "sessions.csv";
  std::ofstream(sessions) << "station,arrival_slot,departure_slot,energy_kwh,battery_kwh,max_power_kw,ev_model\n"
                          << "3," << kFrom + 2 << "," << kFrom + 6 << ",10,60,11,Test EV\n";
  const fs::path out = dir / "day";
  const ShellRun day = Shell(BinEnv() + SourceDir() + "/tools/run_day.sh --config " + SourceDir() +
                             "/config/fleet.yaml --from " + std::to_string(kFrom) + " --to " + std::to_string(kFrom + 3) +
                             " --out " + out.string() + " --port 28560 --round-timeout-ms 20000 --no-plots --no-baselines" +
                             " --set fleet.stations=8 --set fleet.slots=16 --set fleet.sessions_file=" + sessions.string() +
                             kDaySets);
  ASSERT_EQ(day.code, 0) << day.output;
  EXPECT_EQ(FirstCharging(out, kFrom, kFrom + 3).first, kFrom + 2) << "the scenario does not charge first at k0 + 2";
  ExpectKeptLogIsTheFirstCharging(out, kFrom, kFrom + 3);
}

// The aggregator dies mid-horizon: no plan is committed, and every station applies the plan in
// force, its row of the previous horizon's plan at this slot, through the charger physics.
TEST(RunDay, WhenTheGridDiesEveryStationAppliesThePlanInForce) {
  const std::vector<Ev> evs = ReadScenario(Scenario());
  const fs::path dir = Scratch("day_grid_dies");
  // Reservations known: on this small fleet the EV plugged in at k arrives at k, so only a plan
  // that knew of it has power for it in force (under plugged_in that plan would say 0).
  const std::string sets = " --set fleet.stations=8 --set fleet.slots=16 --set fleet.arrivals=known --set fleet.sessions_file=" +
                           Scenario().string();
  const ShellRun day = Shell(BinEnv() + SourceDir() + "/tools/run_day.sh --config " + SourceDir() +
                             "/config/fleet.yaml --from " + std::to_string(kFrom) + " --to " + std::to_string(kFrom + 1) +
                             " --out " + dir.string() + " --port 28400 --round-timeout-ms 20000 --no-plots --no-baselines" +
                             sets + kDaySets);
  ASSERT_EQ(day.code, 0) << day.output;
  // --keep-logs first (the default): one LCM log stays, of the first horizon in which an EV charges.
  ExpectKeptLogIsTheFirstCharging(dir, kFrom, kFrom + 1);
  const int k = kFrom + 2;
  // A long budget, so the negotiation is still running when the grid is killed.
  const ShellRun h = Shell(BinEnv() + SourceDir() + "/tools/run_horizon.sh --config " + SourceDir() +
                           "/config/fleet.yaml --horizon " + std::to_string(k) + " --out " + (dir / "killed").string() +
                           " --state " + (dir / "state").string() + " --port 28500 --no-plots --kill-station grid" +
                           " --kill-after-s 1.5" + sets + " --set termination.max_iterations=100000 --set fleet.warm_max_iterations=0");
  const nlohmann::json s = ReadJson(dir / "killed" / "summary.json");
  EXPECT_EQ(s["exit_codes"]["grid"].get<int>(), 137) << h.output;
  EXPECT_EQ(h.code, 137) << "run_horizon.sh returns the grid's exit code (docs/fleet.md \"Fleet (one horizon over LCM)\")";
  int applied = 0;
  for (int i = 0; i < kStations; ++i) {
    EXPECT_EQ(s["exit_codes"]["station_" + std::to_string(i)].get<int>(), 5) << "station " << i << ": grid silent";
    const nlohmann::json st = ReadJson(dir / "state" / ("station_" + std::to_string(i) + ".json"));
    const nlohmann::json& c = st["committed"][std::to_string(k)];
    ASSERT_FALSE(c.is_null()) << "station " << i << " applied nothing for slot " << k;
    EXPECT_EQ(c["source"].get<std::string>(), "fallback");
    const double planned = st["plans"][std::to_string(k - 1)][1].get<double>();  // slot k of plan k - 1
    const double expected = HandAppliedKw(evs, st, i, k, planned);
    EXPECT_NEAR(c["power_kw"].get<double>(), expected, 1e-12) << "station " << i;
    applied += expected > 0.1 ? 1 : 0;
  }
  EXPECT_GT(applied, 0) << "no station had anything to apply: the test shows nothing";
}

TEST(RunDay, RefusesAStateDirectoryOfAnotherDay) {
  const fs::path dir = Scratch("day_other");
  fs::create_directories(dir / "state");
  std::ofstream(dir / "state" / "day.json") << R"({"config": "/elsewhere.yaml", "sets": [], "from_slot": 0, "to_slot": 3,
                                                 "next_slot": 1, "horizons": {}})";
  const ShellRun r = Shell(DayCommand(dir, 28300));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("belongs to another day"), std::string::npos) << r.output;
}

// The day driver's refusals carry its own name, also those of the checks it makes through
// pev-grid --describe and pev-day-progress, and a refusal writes nothing: no OUT.
TEST(RunDay, RefusesABadSetOrConfigInItsOwnNameAndWritesNothing) {
  const fs::path dir = Scratch("day_bad_set") / "day";
  for (const std::string& args : {std::string(" --set fleet.stations=abc"), std::string(" --set fleet.no_such_key=1"),
                                  std::string(" --config ") + (dir.parent_path() / "missing.yaml").string()}) {
    const ShellRun r = Shell(BinEnv() + SourceDir() + "/tools/run_day.sh --from 64 --to 65 --out " + dir.string() + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.output;
    EXPECT_EQ(r.output.rfind("run_day: ", 0), 0u) << args << ": " << r.output;
    EXPECT_EQ(r.output.find("pev-grid"), std::string::npos) << args << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir)) << args << ": a refused day wrote " << dir;
  }
}

// day.json is data, never shell (issue 11 §4): a next_slot of "BASH_VERSINFO[$(id > F)]+66" once
// ran `id` as bash arithmetic. Now pev-day-progress reads it, and a next_slot that is not an
// integer of the day (injected, missing, negative) exits 2 naming the file and key, runs no
// horizon and leaves day.json as it was.
TEST(RunDay, ANextSlotThatIsNoSlotOfTheDayExits2AndRunsNothing) {
  const fs::path dir = Scratch("day_bad_next");
  const fs::path witness = dir / "pwned";
  std::vector<std::string> sets;  // the day's --set overrides, as DayCommand passes them
  for (const std::string& s : {std::string("fleet.stations=8"), std::string("fleet.slots=16"),
                               "fleet.sessions_file=" + Scenario().string(),
                               "termination.max_iterations=" + std::to_string(kIterations), std::string("dynamics.dt=0.01")})
    sets.push_back(s);
  const nlohmann::json injected = "BASH_VERSINFO[$(id > " + witness.string() + ")]+66";
  for (const nlohmann::json& next : {injected, nlohmann::json(), nlohmann::json(-5)}) {
    fs::remove_all(dir / "state");
    fs::remove_all(dir / "horizons");
    fs::create_directories(dir / "state");
    nlohmann::json day = {{"config", fs::path(SourceDir() + "/config/fleet.yaml").lexically_normal().string()},
                          {"sets", sets}, {"from_slot", kFrom}, {"to_slot", kTo}, {"horizons", nlohmann::json::object()}};
    if (!next.is_null()) day["next_slot"] = next;
    const std::string text = day.dump(1);
    std::ofstream(dir / "state" / "day.json") << text;
    const ShellRun r = Shell(DayCommand(dir, 28300));
    EXPECT_EQ(r.code, 2) << next << ": " << r.output;
    EXPECT_NE(r.output.find((dir / "state" / "day.json").string() + ":"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("key 'next_slot'"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(witness)) << "day.json's contents ran as shell";
    EXPECT_FALSE(fs::exists(dir / "horizons" / std::to_string(kFrom))) << "a horizon ran";
    EXPECT_FALSE(fs::exists(dir / "summary.json"));
    std::ifstream in(dir / "state" / "day.json");
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), text) << "day.json was rewritten";
  }
}

TEST(PevDay, ACorruptStationStateIsBadInputNamingTheFile) {
  const fs::path dir = Scratch("day_corrupt");
  fs::create_directories(dir / "state");
  std::ofstream(dir / "state" / "station_2.json") << "{\"station\": 2, \"committed\": {\"70\": {\"sess";
  const ShellRun r = Shell(BinDir() + "/pev-day --config " + SourceDir() + "/config/fleet.yaml --from 68 --to 70" +
                           " --state " + (dir / "state").string() + " --out " + (dir / "out").string() +
                           " --set fleet.stations=8 --set fleet.sessions_file=" + Scenario().string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("station_2.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

}  // namespace
}  // namespace pevsched::fleet_test
