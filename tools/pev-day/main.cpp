// pev-day: the report of a day of receding-horizon charging (docs/day.md "A day of charging").
// Reads the fleet config, the scenario and the station state files that tools/run_day.sh left,
// computes the day's KPIs, solves the whole day offline with Ipopt (perfect foresight), runs
// the uncontrolled and centralised-MPC baselines, and writes OUT/summary.json, day.csv,
// sessions.csv and the PNG plots. Exit 0 ok, 1 Ipopt or a write failed, 2 bad input, 3 the
// report is written but no horizon of the day committed a plan (every slot ran on fallback).
// --peer NAME=FILE scores a peer's schedule the same way; --peer-inputs FILE writes only the day's
// setup for a peer scheduler (day/peer_schedule.hpp, tools/peers/acn_peer.py).
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/config_error.hpp"
#include "day/baselines.hpp"
#include "day/day_deliverable.hpp"
#include "day/day_kpis.hpp"
#include "day/day_progress.hpp"
#include "day/day_report.hpp"
#include "day/fleet_day.hpp"
#include "day/peer_schedule.hpp"
#include "io/output_dir.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/state/station_state.hpp"
#include "charger/utc_time.hpp"
#include "fleet/ocpp_sessions.hpp"

using namespace pevsched;
namespace fs = std::filesystem;

namespace {

struct Args {
  std::string config, state_dir, out_dir, progress;
  std::vector<std::string> overrides;
  bool overrides_given = false;  // --set given at all (an empty list is not "as day.json")
  std::vector<std::string> peers;  // --peer NAME=FILE (day/peer_schedule.hpp)
  std::string peer_inputs;
  int64_t k0 = -1, k1 = -1;
  bool baselines = true, plots = true;
  double ipopt_tol = 1e-8;
};

// --peer-inputs FILE: the day's setup for a peer scheduler (tools/peers/acn_peer.py), and nothing else.
int WritePeerInputs(const FleetInputs& in, const Args& a) {
  WriteFileAtomic(a.peer_inputs, PeerInputsJson(in, BuildDayProblem(in, a.k0, a.k1)).dump(1) + "\n");
  return 0;
}

// Fills what the command line left out from the day's record (STATE/day.json, written by
// tools/run_day.sh and pev-sim --day) and refuses what disagrees with it: a report of another
// config, other --sets or slots the day did not run would be a wrong answer that looks right.
void ReconcileWithDay(Args* a, const std::string& progress_path) {
  if (!fs::exists(progress_path)) {
    if (a->config.empty() || a->k0 < 0 || a->k1 < 0)
      throw ConfigError(progress_path, 0, "", "no day record here: give --config, --from and --to (and the day's --set)");
    return;
  }
  const DayProgress record = LoadDayProgress(progress_path);
  const DayIdentity& day = record.day;
  const int64_t ran_to = record.next_slot - 1;
  auto disagree = [&](const std::string& option, const std::string& given, const std::string& key,
                      const std::string& recorded) {
    throw ConfigError(option + " " + given, 0, key,
                      fmt::format("disagrees with the day's record {} ({}: {}); leave it out to use the record's",
                                  progress_path, key, recorded));
  };
  if (a->config.empty()) a->config = day.config;
  else if (fs::absolute(a->config).lexically_normal().string() != day.config) disagree("--config", a->config, "config", day.config);
  if (!a->overrides_given) a->overrides = day.sets;
  else if (a->overrides != day.sets)
    disagree("--set", nlohmann::json(a->overrides).dump(), "sets", nlohmann::json(day.sets).dump());
  if (a->k0 < 0) a->k0 = day.from_slot;
  if (a->k1 < 0) a->k1 = std::min(day.to_slot, ran_to);
  auto in_day = [&](const char* option, int64_t k) {
    if (k < day.from_slot || k > day.to_slot)
      throw ConfigError(fmt::format("{} {}", option, k), 0, "from_slot..to_slot",
                        fmt::format("expected a slot of the day, {}..{} (the day's record {})", day.from_slot,
                                    day.to_slot, progress_path));
  };
  in_day("--from", a->k0);
  in_day("--to", a->k1);
  if (a->k1 > ran_to)
    throw ConfigError("--to " + std::to_string(a->k1), 0, "next_slot",
                      fmt::format("the day's record {} has run horizons {}..{} only (next_slot {})", progress_path,
                                  day.from_slot, ran_to, ran_to + 1));
}

// The horizons of [k0, k1] that the day's record (tools/run_day.sh's, or pev-sim --day's)
// finished: how many, how many committed a plan, and their wall time.
struct RecordedHorizons {
  int horizons = 0, committed = 0;
  double wall_s = 0.0;
};

RecordedHorizons ReadRecordedHorizons(const std::string& progress_path, int64_t k0, int64_t k1) {
  RecordedHorizons r;
  if (!fs::exists(progress_path)) return r;
  const DayProgress record = LoadDayProgress(progress_path);  // checked: day_progress.hpp
  for (const auto& [k, h] : record.horizons.items()) {
    const int64_t slot = std::stoll(k);
    if (slot < k0 || slot > k1) continue;
    ++r.horizons;
    r.committed += h.at("committed").get<bool>() ? 1 : 0;
    r.wall_s += h.at("wall_s").get<double>();
  }
  return r;
}

// A state directory without a single station file holds no day: every slot would count as
// missing and the report would score nothing as if the fleet had delivered nothing. Only a day
// whose record says every horizon ran and none committed may have none (every fleet was killed
// before a station applied anything: a failed day, reported as such, exit 3).
void RequireStateFiles(const std::string& dir, int stations, const RecordedHorizons& recorded) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw ConfigError("--state " + dir, 0, "", fs::exists(dir, ec) ? "expected a directory" : "no such directory");
  for (int i = 0; i < stations; ++i)
    if (fs::exists(StationStatePath(dir, i), ec)) return;
  if (recorded.horizons > 0 && recorded.committed == 0) return;
  throw ConfigError("--state " + dir, 0, "",
                    fmt::format("no station state file (station_0.json .. station_{}.json): not a day's state directory",
                                stations - 1));
}

int Report(Args a) {
  const auto start = std::chrono::steady_clock::now();
  const std::string progress_path = a.progress.empty() ? (fs::path(a.state_dir) / "day.json").string() : a.progress;
  ReconcileWithDay(&a, progress_path);
  FleetInputs in = LoadFleetInputs(LoadFleetConfig(a.config, a.overrides));
  // chargers.source: ocpp: the sessions are the chargers', numbered as the day's last horizon
  // numbered them in the station files (docs/ocpp.md "The station's side").
  if (in.config.chargers.ocpp) in.sessions = OcppSessions(in.config, a.state_dir, a.k1, charger::NowUtc()).sessions;
  // A signalled day is scored against its events as last fetched, not judged stale by the time
  // pev-day runs (docs/openadr.md "Scoring a signalled day").
  in.data.grid_signal.now_unix_s = in.data.grid_signal.fetched_unix_s;
  if (a.k0 < 0 || a.k1 < a.k0) throw ConfigError("command line", 0, "--from/--to", "0 <= from <= to");
  if (!a.peer_inputs.empty()) return WritePeerInputs(in, a);
  const RecordedHorizons recorded = ReadRecordedHorizons(progress_path, a.k0, a.k1);
  RequireStateFiles(a.state_dir, in.config.stations, recorded);
  const FleetDay fleet = LoadFleetDay(a.state_dir, in, a.k0, a.k1);
  const DayProblem day = BuildDayProblem(in, a.k0, a.k1);
  std::vector<PeerSchedule> peers;  // read before any solve: a bad file writes nothing
  for (const std::string& p : a.peers) peers.push_back(LoadPeerSchedule(p, in, a.k0, a.k1));
  RequireDistinctPeerNames(peers);
  IpoptOptions ipopt;
  ipopt.tolerance = a.ipopt_tol;

  const OfflineRun offline = RunOffline(in, day, ipopt);
  if (!offline.solution.ok()) {
    std::cerr << "pev-day: the offline day problem: " << offline.solution.BriefReport() << "\n";
    return 1;
  }
  const double f_star = offline.solution.f_star;
  const DayDeliverable most = ComputeDayDeliverable(BuildWindowLp(in, day), ipopt);
  if (!most.ok()) {
    std::cerr << "pev-day: the max-deliverable LPs: " << ToString(most.max_lp.status) << " " << most.max_lp.message
              << ", " << ToString(most.servable_lp.status) << " " << most.servable_lp.message << "\n";
    return 1;
  }
  const double max_kwh = most.max_deliverable_kwh;
  const FleetConfig& c = in.config;
  nlohmann::json summary = KpisJson(c, ComputeDayKpis(in, day, fleet.schedule), f_star, max_kwh);
  if (c.chargers.ocpp) {
    // What the meters saw against P(t): the plans' kW·slot over the cap above says what was
    // asked; this says what was drawn (an ignoring charger draws before anyone can know).
    const std::vector<double> metered = OcppMeteredFleetKw(c, a.state_dir, a.k0, a.k1);
    double over = 0.0, peak = 0.0;
    int slots_over = 0;
    for (size_t t = 0; t < metered.size(); ++t) {
      const double excess = metered[t] - day.problem.b[t];
      over += std::max(excess, 0.0);
      slots_over += excess > 1e-9;
      peak = std::max(peak, metered[t]);
    }
    summary["metered"] = {{"capacity_violation_kw_slots", over}, {"slots_over_cap", slots_over}, {"peak_kw", peak},
                          {"fleet_kw", metered}};
  }
  summary["max_deliverable_kwh"] = max_kwh;
  summary["max_deliverable_departed_kwh"] = most.max_deliverable_departed_kwh;
  summary["sessions_fully_servable_share"] = most.sessions_fully_servable_share;
  summary["sessions_arrived_before_window"] = most.sessions_arrived_before_window;
  summary["deliverable_lp"] = {{"ipopt_status", ToString(most.max_lp.status)},
                               {"ipopt_solve_s", most.max_lp.solve_s},
                               {"servable_ipopt_status", ToString(most.servable_lp.status)},
                               {"servable_ipopt_solve_s", most.servable_lp.solve_s}};
  const double horizons_wall = recorded.wall_s;
  const int committed = recorded.committed, horizons = recorded.horizons;
  summary["from_slot"] = a.k0;
  summary["to_slot"] = a.k1;
  summary["from_local_time"] = FormatLocalTime(c.clock.At(a.k0));
  summary["stations"] = c.stations;
  summary["slots_per_horizon"] = c.slots;
  summary["horizons"] = horizons;
  summary["horizons_committed"] = committed;
  summary["station_slots_from_plan"] = fleet.slots_from_plan;
  summary["station_slots_from_fallback"] = fleet.slots_from_fallback;
  summary["station_slots_missing"] = fleet.slots_missing;
  summary["wall_s"] = horizons_wall;  // the fleet's horizons, as run_day.sh timed them
  summary["offline"] = KpisJson(c, ComputeDayKpis(in, day, offline.schedule), f_star, max_kwh);
  summary["offline"]["ipopt_status"] = ToString(offline.solution.status);
  summary["offline"]["ipopt_solve_s"] = offline.solution.solve_s;
  summary["offline"]["sessions"] = day.session_of_agent.size();

  std::optional<DaySchedule> uncontrolled;
  std::optional<CentralisedMpcRun> mpc;
  if (a.baselines) {
    uncontrolled = RunUncontrolled(in, a.k0, a.k1);
    mpc = RunCentralisedMpc(in, a.k0, a.k1, ipopt);
    summary["baselines"]["uncontrolled"] = KpisJson(c, ComputeDayKpis(in, day, *uncontrolled), f_star, max_kwh);
    nlohmann::json m = KpisJson(c, ComputeDayKpis(in, day, mpc->schedule), f_star, max_kwh);
    m["horizons"] = mpc->horizons;
    m["horizons_failed"] = mpc->horizons_failed;
    m["ipopt_solve_s"] = mpc->ipopt_solve_s;
    m["wall_s"] = mpc->wall_s;
    summary["baselines"]["centralised_mpc"] = m;
    if (mpc->wall_s > 0) summary["wall_ratio_vs_centralised_mpc"] = horizons_wall / mpc->wall_s;
  }
  if (!peers.empty()) summary["peers"] = PeersKpisJson(in, day, peers, f_star, max_kwh);
  DaySchedules all{&fleet.schedule, uncontrolled ? &*uncontrolled : nullptr, mpc ? &mpc->schedule : nullptr,
                   &offline.schedule, {}};
  for (const PeerSchedule& p : peers) all.peers.emplace_back(p.name, &p.schedule);
  summary["report_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  fs::create_directories(a.out_dir);
  WriteFileAtomic(fs::path(a.out_dir) / "day.csv", DayCsv(in, day, all));
  WriteFileAtomic(fs::path(a.out_dir) / "sessions.csv", DaySessionsCsv(in, day, all));
  WriteFileAtomic(fs::path(a.out_dir) / "summary.json", summary.dump(1) + "\n");
  if (a.plots) {
    const std::string cmd = fmt::format("'{}' '{}' '{}' > /dev/null 2>&1", PEV_PLOT_PYTHON, PEV_DAY_PLOT_SCRIPT, a.out_dir);
    if (std::system(cmd.c_str()) != 0) std::cerr << "pev-day: plots skipped (python3-matplotlib missing?)\n";
  }
  std::cout << fmt::format(
      "day {}..{}: delivered {:.1f} of max-deliverable {:.1f} kWh ({:.1f} %), fully served {:.1f} % vs servable {:.1f} %,"
      " {} {:.2f} kW·slot, cost ratio vs offline {:.4f} -> {}/summary.json\n",
      a.k0, a.k1, summary["energy_delivered_in_window_kwh"].get<double>(), max_kwh,
      100.0 * summary["delivered_vs_max_share"].get<double>(), 100.0 * summary["sessions_fully_served_share"].get<double>(),
      100.0 * most.sessions_fully_servable_share, GridErrorKey(c), summary[GridErrorKey(c)].get<double>(),
      summary["cost_ratio_vs_offline"].get<double>(), a.out_dir);
  std::cout << BaselinesLine(summary) << "\n";
  // A day in which the fleet never agreed is a failed day, whatever the fallback delivered:
  // scripts and CI must not read it as a success.
  if (horizons > 0 && committed == 0) {
    std::cerr << "pev-day: none of the day's " << horizons << " horizons committed a plan\n";
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pev-day: KPIs of a day of receding-horizon charging, against the offline optimum and baselines"};
  Args a;
  app.add_option("--config", a.config, "fleet config (YAML; default: the one STATE/day.json records)")
      ->check(CLI::ExistingFile);
  CLI::Option* sets =
      app.add_option("--set", a.overrides, "override a config key: key.path=value (repeatable; default: day.json's)");
  app.add_option("--from", a.k0, "first committed slot k0 (default: day.json's first)")->check(CLI::NonNegativeNumber);
  app.add_option("--to", a.k1, "last committed slot k1 (default: day.json's last run)")->check(CLI::NonNegativeNumber);
  app.add_option("--state", a.state_dir, "the day's state directory (station_<i>.json, day.json)")->required();
  app.add_option("--out", a.out_dir, "write summary.json, day.csv, sessions.csv and PNGs here")->required();
  app.add_option("--progress", a.progress, "run_day.sh's horizon record (default STATE/day.json)");
  app.add_option("--ipopt-tol", a.ipopt_tol, "Ipopt tolerance of the offline and MPC solves");
  app.add_option("--peer", a.peers, "also score a peer's schedule, NAME=FILE (tools/peers/acn_peer.py's CSV; repeatable)");
  app.add_option("--peer-inputs", a.peer_inputs, "write the day's setup for a peer scheduler to FILE (JSON) and exit");
  app.add_flag("!--no-baselines", a.baselines, "skip the uncontrolled and centralised-MPC baselines");
  app.add_flag("!--no-plots", a.plots, "skip the PNG plots");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  a.overrides_given = sets->count() > 0;
  try {
    return Report(a);
  } catch (const ConfigError& e) {
    std::cerr << "pev-day: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pev-day: " << e.what() << "\n";
    return 1;
  }
}
