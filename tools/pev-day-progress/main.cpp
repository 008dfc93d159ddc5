// pev-day-progress: tools/run_day.sh's bookkeeping of STATE/day.json, in C++ so the shell never
// reads the file (issue 11 §4: a next_slot of "BASH_VERSINFO[$(id > F)]+66" ran `id` when the
// shell evaluated it). src/day/day_progress.hpp checks the file.
//
//   pev-day-progress start --progress FILE --config C --from K0 --to K1 [--set S]...
//       creates FILE for that day if it is missing (next_slot K0), checks it is that day's,
//       and prints the horizons still to run, next_slot..K1, one per line.
//   pev-day-progress record --progress FILE --horizon K --exit CODE --summary SUMMARY.json
//       records horizon K (= next_slot) as finished; next_slot becomes K + 1.
// Exit 0 ok, 2 bad input (the message names the file, the line, the key), 1 cannot write.
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "config/config_error.hpp"
#include "config/limits.hpp"
#include "day/day_progress.hpp"

using namespace pevsched;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{"pev-day-progress: the day's progress file (STATE/day.json) for tools/run_day.sh"};
  app.require_subcommand(1);
  std::string progress, config, summary;
  std::vector<std::string> sets;
  int64_t k0 = -1, k1 = -1, k = -1;
  int code = 0;
  CLI::App* start = app.add_subcommand("start", "create or check day.json; print the horizons still to run");
  start->add_option("--progress", progress, "day.json")->required();
  start->add_option("--config", config, "the fleet config")->required();
  start->add_option("--from", k0, "first slot of the day")->required();
  start->add_option("--to", k1, "last slot of the day")->required();
  start->add_option("--set", sets, "the day's --set overrides, in order");
  CLI::App* record = app.add_subcommand("record", "record horizon K as finished");
  record->add_option("--progress", progress, "day.json")->required();
  record->add_option("--horizon", k, "the horizon that finished")->required();
  record->add_option("--exit", code, "its run_horizon.sh exit code")->required();
  record->add_option("--summary", summary, "its summary.json")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*start) {
      if (k0 < 0 || k1 < k0 || k1 > limits::kMaxAbsoluteSlot)
        throw ConfigError("command line", 0, "--from/--to",
                          "expected 0 <= from <= to <= " + std::to_string(limits::kMaxAbsoluteSlot));
      const DayIdentity day{fs::absolute(config).lexically_normal().string(), sets, k0, k1};
      DayProgress p;
      if (fs::exists(progress)) {
        p = LoadDayProgress(progress, &day);
      } else {
        p.day = day;
        p.next_slot = k0;
        SaveDayProgress(progress, p);
      }
      for (int64_t slot = p.next_slot; slot <= k1; ++slot) std::cout << slot << "\n";
    } else {
      DayProgress p = LoadDayProgress(progress);
      RecordHorizon(&p, k, code, summary);
      SaveDayProgress(progress, p);
    }
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << "pev-day-progress: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pev-day-progress: " << e.what() << "\n";
    return 1;
  }
}
