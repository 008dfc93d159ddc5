// pev-sim: every agent in one process. Reproduces the paper's experiments and runs large
// networks; see docs/pev-sim.md "pev-sim".
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/config_error.hpp"
#include "config/sim_config.hpp"
#include "config/sweep.hpp"
#include "sim/experiment.hpp"
#include "sim/fleet_sim_config.hpp"
#include "day/day_progress.hpp"
#include "sim/sim_day.hpp"
#include "charging/config/fleet_config.hpp"
#include "io/output_dir.hpp"
#include "sim/sim_outputs.hpp"

#include "embedded_default_config.hpp"

namespace {

enum class ExitCode { kOk = 0, kFailure = 1, kBadInput = 2 };
int Exit(ExitCode c) { return static_cast<int>(c); }

class Progress {
 public:
  Progress(size_t runs, int64_t budget) : runs_(runs), budget_(budget), tty_(::isatty(2) != 0) {}
  void operator()(size_t run, int64_t k) {
    if (!tty_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    std::fprintf(stderr, "\r  run %zu/%zu  iteration %lld/%lld   ", run + 1, runs_,
                 static_cast<long long>(k), static_cast<long long>(budget_));
  }
  void Done() {
    if (tty_) std::fprintf(stderr, "\r%60s\r", "");
  }

 private:
  size_t runs_;
  int64_t budget_;
  bool tty_;
  std::chrono::steady_clock::time_point last_{};
};

int RunPlots(const std::string& dir) {
  const std::string cmd =
      fmt::format("'{}' '{}' '{}' >/dev/null 2>&1", PEV_PLOT_PYTHON, PEV_PLOT_SCRIPT, dir);
  return std::system(cmd.c_str());
}

// A word as the shell reads it back: bare if it holds only characters no shell treats
// specially, else in single quotes (a ' inside as '\'').
std::string ShellWord(const std::string& word) {
  const bool bare = !word.empty() && word.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                            "0123456789_./=:,+-@%") == std::string::npos;
  if (bare) return word;
  std::string out = "'";
  for (const char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The pev-day command that scores a day pev-sim --day wrote, complete as printed: the pev-day
// beside this pev-sim, absolute paths, the day's config, range and every --set given.
std::string ScoreCommand(const std::string& config_path, const std::vector<std::string>& overrides, int64_t k0,
                         int64_t k1, const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const fs::path day = ec ? fs::path("pev-day") : self.parent_path() / "pev-day";
  const fs::path out = fs::absolute(out_dir);
  std::string cmd = fmt::format("{} --config {} --from {} --to {} --state {} --out {}", ShellWord(day.string()),
                                ShellWord(fs::absolute(config_path).lexically_normal().string()), k0, k1,
                                ShellWord((out / "state").string()), ShellWord((out / "score").string()));
  for (const std::string& set : overrides) cmd += " --set " + ShellWord(set);
  return cmd;
}

// STATE/day.json as tools/run_day.sh records a day (day/day_progress.hpp), so pev-day reads the
// config, the --set overrides, the slots and each horizon's wall time from it. wall_s is the
// horizon's own time, without the Ipopt benchmark, as run_day.sh times the fleet's.
void SaveDayRecord(const std::string& config_path, const std::vector<std::string>& overrides, int64_t k0,
                   const std::vector<pevsched::SimDayHorizon>& rows, const std::string& path) {
  pevsched::DayProgress p;
  p.day = {std::filesystem::absolute(config_path).lexically_normal().string(), overrides, k0,
           k0 + static_cast<int64_t>(rows.size()) - 1};
  p.next_slot = k0;
  for (const auto& h : rows)
    pevsched::RecordHorizonSummary(&p, h.horizon, 0,
                                   {{"committed", h.committed}, {"reason", h.criterion}, {"iterations", h.iterations},
                                    {"relative_gap", h.relative_gap}, {"wall_s", std::max(0.0, h.wall_s - h.benchmark_s)}});
  pevsched::SaveDayProgress(path, p);
}

// pev-sim --day K0:K1: the receding-horizon day in process (sim/sim_day.hpp).
int RunDay(const std::string& config_path, const std::vector<std::string>& overrides, const std::string& range,
           const std::string& out_dir) {
  int64_t k0 = 0, k1 = -1;
  pevsched::FleetInputs in;
  try {
    const size_t colon = range.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument(range);
      size_t used0 = 0, used1 = 0;
      k0 = std::stoll(range.substr(0, colon), &used0);
      k1 = std::stoll(range.substr(colon + 1), &used1);
      if (used0 != colon || used1 != range.size() - colon - 1) throw std::invalid_argument(range);
    } catch (const std::logic_error&) {
      throw pevsched::ConfigError("--day", 0, "--day", "expected K0:K1 (first and last slot), got '" + range + "'");
    }
    if (k0 < 0 || k1 < k0) throw pevsched::ConfigError("--day", 0, "--day", "expected 0 <= K0 <= K1, got '" + range + "'");
    if (config_path.empty()) throw pevsched::ConfigError("--day", 0, "--config", "a fleet config (--config FILE)");
    in = pevsched::LoadFleetInputs(pevsched::LoadFleetConfig(config_path, overrides));
  } catch (const pevsched::ConfigError& e) {
    std::cerr << "pev-sim: " << e.what() << "\n";
    return Exit(ExitCode::kBadInput);
  }
  try {
    pevsched::StagedOutputDir out(out_dir);
    const auto start = std::chrono::steady_clock::now();
    // Progress as tools/run_day.sh gives it: on a terminal one line on stderr rewritten in
    // place; otherwise (a pipe, a file) one line per horizon on stdout as it finishes.
    const bool tty = isatty(STDOUT_FILENO) != 0 && isatty(STDERR_FILENO) != 0;
    const auto rows = pevsched::RunSimulatedDay(in, k0, k1, (out.path() / "state").string(), [&](const auto& h) {
      const std::string line = fmt::format("horizon {} ({} of {}): {} iterations, gap {:.2e}, projection {:.3f} kW, {:.1f} s",
                                           h.horizon, h.horizon - k0 + 1, k1 - k0 + 1, h.iterations, h.relative_gap,
                                           h.projection_kw, h.wall_s);
      if (tty)
        std::cerr << "\rpev-sim: " << line << "   " << std::flush;
      else
        std::cout << "pev-sim: " << line << "\n" << std::flush;
    });
    if (tty) std::cerr << "\n";
    std::string csv = "horizon,warm_started,iterations,criterion,f_final,f_star,relative_gap,negotiated_relative_gap,projection_kw,balance_error_rel,wall_s\n";
    nlohmann::json horizons = nlohmann::json::array();
    for (const auto& h : rows) {
      csv += fmt::format("{},{},{},{},{:.10g},{:.10g},{:.6g},{:.6g},{:.6g},{:.3g},{:.3f}\n", h.horizon, h.warm_started ? 1 : 0,
                         h.iterations, h.criterion, h.f_final, h.f_star, h.relative_gap, h.negotiated_relative_gap,
                         h.projection_kw, h.balance_error_rel, h.wall_s);
      horizons.push_back({{"horizon", h.horizon}, {"warm_started", h.warm_started}, {"iterations", h.iterations},
                          {"criterion", h.criterion}, {"relative_gap", h.relative_gap},
                          {"negotiated_relative_gap", h.negotiated_relative_gap}, {"projection_kw", h.projection_kw},
                          {"balance_error_rel", h.balance_error_rel}, {"wall_s", h.wall_s}});
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.WriteFile("horizons.csv", csv);
    SaveDayRecord(config_path, overrides, k0, rows, (out.path() / "state" / "day.json").string());
    out.WriteFile("summary.json", nlohmann::json{{"from", k0}, {"to", k1}, {"stations", in.config.stations},
                                                 {"arrivals", pevsched::ToString(in.config.arrivals)},
                                                 {"horizons", horizons}, {"wall_s", wall_s}}.dump(1) + "\n");
    out.Commit();
    std::vector<double> gaps;
    for (const auto& h : rows) gaps.push_back(h.relative_gap);
    std::sort(gaps.begin(), gaps.end());
    std::cout << fmt::format("day {}..{}: {} horizons in {:.1f} s, median gap {:.2e}, worst {:.2e}; state in {}/state\n"
                             "score it: {}\n",
                             k0, k1, rows.size(), wall_s, gaps[gaps.size() / 2], gaps.back(), out_dir,
                             ScoreCommand(config_path, overrides, k0, k1, out_dir));
  } catch (const pevsched::ConfigError& e) {
    std::cerr << "pev-sim: " << e.what() << "\n";
    return Exit(ExitCode::kBadInput);
  } catch (const std::exception& e) {
    std::cerr << "pev-sim: " << e.what() << "\n";
    return Exit(ExitCode::kFailure);
  }
  return Exit(ExitCode::kOk);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pev-sim: run resource-allocation dynamics on one instance, all agents in one "
               "process, against Ipopt's centralised optimum"};
  std::string config_path, out_dir, state_dir;
  std::vector<std::string> overrides, sweeps;
  bool no_plots = false;
  app.add_option("--config", config_path, "YAML config (default: the embedded paper Fig. 1)")
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "output directory (replaced atomically)")->required();
  app.add_option("--set", overrides, "override a config key: key.path=value (repeatable)");
  app.add_option("--sweep", sweeps,
                 "sweep a run key over values: key=v1,v2,... (repeatable; the cartesian product "
                 "of all sweeps expands every run)");
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  std::string day_range;
  app.add_option("--day", day_range,
                 "fleet config only: run horizons K0..K1 as a day in process (K0:K1), writing the station "
                 "state files to OUT/state for pev-day, and OUT/summary.json, OUT/horizons.csv");
  app.add_option("--state", state_dir,
                 "fleet config only: build the horizon from this MPC state directory (tools/run_day.sh's OUT/state)")
      ->check(CLI::ExistingDirectory);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : Exit(ExitCode::kBadInput);
  }

  if (!day_range.empty()) return RunDay(config_path, overrides, day_range, out_dir);

  pevsched::SimConfig config;
  try {
    const pevsched::ConfigNode root =
        config_path.empty()
            ? pevsched::ConfigNode::Parse(pevsched::kEmbeddedDefaultConfig,
                                          "<embedded config/paper_fig1.yaml>", overrides)
            : pevsched::ConfigNode::Load(config_path, overrides);
    pevsched::ExpandSweeps(root, sweeps);
    if (!state_dir.empty() && (config_path.empty() || !pevsched::IsFleetConfig(root)))
      throw pevsched::ConfigError("--state", 0, "--state", "a fleet config (--config with a fleet: section)");
    // A fleet config (config/fleet.yaml) runs its PEV horizon fleet.horizon.
    config = !config_path.empty() && pevsched::IsFleetConfig(root)
                 ? pevsched::ReadFleetSimConfig(root, config_path, state_dir)
                 : pevsched::ReadSimConfig(root);
  } catch (const pevsched::ConfigError& e) {
    std::cerr << "pev-sim: " << e.what() << "\n";
    return Exit(ExitCode::kBadInput);
  }

  Progress progress(config.runs.size(), config.termination.max_iterations);
  pevsched::ExperimentResult result;
  std::string error;
  // One line per run as it finishes (flushed, so a pipe sees it too), after the optimum's.
  const auto run_done = [&progress](const pevsched::ExperimentResult& so_far, size_t index) {
    progress.Done();
    if (index == 0)
      std::cout << fmt::format("F* = {:.10g} (Ipopt {}, {:.3f} s)\n", so_far.optimum.f_star,
                               pevsched::ToString(so_far.optimum.status), so_far.optimum.solve_s);
    const pevsched::RunResult& run = so_far.runs[index];
    std::cout << fmt::format("{:<22} {:<17} k={:<6} rel.residual={:.3e} balance={:.1e} ({:.1f} s)\n",
                             run.spec.label, pevsched::ToString(run.summary.criterion),
                             run.summary.result_iteration, run.final_relative_residual,
                             run.summary.max_balance_error, run.wall_s)
              << std::flush;
  };
  if (!pevsched::RunExperiment(config, std::ref(progress), &result, &error, run_done)) {
    progress.Done();
    std::cerr << "pev-sim: " << error << "\n";
    return Exit(ExitCode::kFailure);
  }
  progress.Done();

  try {
    pevsched::StagedOutputDir out(out_dir);
    pevsched::WriteSimOutputs(config, result, out);
    if (!no_plots && RunPlots(out.path().string()) != 0)
      std::cerr << "pev-sim: warning: plotting failed (is python3-matplotlib installed?)\n";
    out.Commit();
  } catch (const std::exception& e) {
    std::cerr << "pev-sim: cannot write " << out_dir << ": " << e.what() << "\n";
    return Exit(ExitCode::kFailure);
  }

  std::cout << "wrote " << out_dir << "/summary.json\n";
  return Exit(ExitCode::kOk);
}
