// pev-intruder: the intruder of src/fleet/intruder.hpp as a process, for a whole day of
// horizons on one port (tools/chaos_day.py). Runs until SIGINT or SIGTERM, then writes what it
// sent as JSON to --out (temp file, rename). Exit 0, 1 if the bus cannot be opened, 2 bad flags.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "fleet/intruder.hpp"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pev-intruder: forge and replay fleet messages, without keys or with one station's"};
  pevsched::IntruderOptions o;
  std::string out;
  app.add_option("--lcm-url", o.url, "the fleet's udpm URL, as the services get it")->required();
  app.add_option("--stations", o.stations, "stations in the fleet (the grid agent is this id)")->required()
      ->check(CLI::Range(1, 100000));
  app.add_flag("--replay", o.replay, "also replay sealed messages heard and forge the grid's decisions and commits");
  app.add_option("--seed", o.seed, "seed of the junk it sends and of the recordings it replays");
  std::string stolen;
  app.add_option("--stolen-key", stolen, "a station's key file: also act as that insider (announce, commit, speak as another)");
  app.add_option("--out", out, "write the counts of what it sent here (JSON) when stopped");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!stolen.empty()) {
    const pevsched::KeyFileResult k = pevsched::ReadPartyKeys(stolen);
    if (k.status != pevsched::KeyFileStatus::kOk) {
      std::cerr << "pev-intruder: " << k.error << "\n";
      return 2;
    }
    o.stolen = k.keys;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  pevsched::IntruderStats s;
  std::cerr << "pev-intruder: listening on " << o.url << "\n";
  if (!pevsched::RunIntruder(o, g_stop, &s)) {
    std::cerr << "pev-intruder: cannot open the fleet's groups of " << o.url << "\n";
    return 1;
  }
  const nlohmann::json j = {{"runs_heard", s.runs_heard}, {"bursts", s.bursts}, {"forged", s.forged},
                            {"junk", s.junk}, {"replayed_this_run", s.replayed_this_run},
                            {"replayed_earlier", s.replayed_earlier}, {"plans_forged", s.plans_forged},
                            {"insider_forged", s.insider_forged},
                            {"forged_plan_kw", pevsched::kIntruderPlanKw}};
  if (out.empty()) {
    std::cout << j.dump(1) << "\n";
    return 0;
  }
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp);
    f << j.dump(1) << "\n";
    if (!f.good()) {
      std::cerr << "pev-intruder: cannot write " << tmp << "\n";
      return 1;
    }
  }
  std::filesystem::rename(tmp, out);
  return 0;
}
