// pev-signals: the grid-signal client beside pev-grid (docs/openadr.md "The signal path"). Polls an
// OpenADR 3 VTN for the configured program's events every openadr.poll_interval_s, each poll
// bounded by openadr.timeout_s, and writes the signal file atomically after each; with --state,
// POSTs a report of each slot the fleet committed. Horizons read the file and never wait on
// the network.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "config/config_error.hpp"
#include "io/stop_signal.hpp"
#include "openadr/signal_poller.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/scenario/grid_power.hpp"

using namespace pevsched;

namespace {

double NowUnixS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Reports each slot every station has applied, once, against the event whose cap was in
// force there (else the first event in force).
class SlotReporter {
 public:
  SlotReporter(const FleetConfig& c, std::string state_dir) : config_(c), state_dir_(std::move(state_dir)) {}

  void Step(VtnClient& vtn, const SignalFile& file) {
    LoadedSignal signal = LoadSignal(config_.openadr, file.fetched_unix_s);  // the events as fetched: never stale
    for (CommittedSlotReport& r : SlotsToReport(state_dir_, config_.stations, reported_)) {
      reported_ = r.slot;
      r.event_id = SignalOnSlots(signal, config_.clock, r.slot, 1).cap_event[0];
      if (r.event_id.empty() && !file.events.empty()) r.event_id = file.events.front().value("id", std::string());
      std::string error;
      if (r.event_id.empty())
        std::cerr << fmt::format("pev-signals: slot {} not reported: no event in force to report on\n", r.slot);
      else if (!vtn.PostReport(ReportJson(r, config_.fleet_id, SlotStartUtcS(config_.clock, r.slot)), &error))
        std::cerr << "pev-signals: slot " << r.slot << " report failed: " << error << "\n";
      else
        std::cerr << fmt::format("pev-signals: reported slot {}: planned {:.3f} kW, applied {:.3f} kW\n", r.slot,
                                 r.planned_kw, r.applied_kw);
    }
  }

 private:
  const FleetConfig& config_;
  std::string state_dir_;
  int64_t reported_ = -1;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pev-signals: polls an OpenADR 3 VTN into the grid-signal file"};
  std::string config_file = "config/fleet.yaml", state_dir;
  std::vector<std::string> sets;
  int64_t polls = 0;
  app.add_option("--config", config_file, "fleet config with grid.signals: openadr3");
  app.add_option("--set", sets, "key.path=value override")->take_all();
  app.add_option("--state", state_dir, "report each slot the fleet committed in this state directory");
  app.add_option("--polls", polls, "stop after this many polls (0: until SIGTERM)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    const FleetConfig config = LoadFleetConfig(config_file, sets);
    if (config.signals != SignalSource::kOpenAdr3)
      throw ConfigError(config_file, 0, "grid.signals", "pev-signals needs grid.signals: openadr3");
    const OpenAdrOptions& o = config.openadr;
    VtnClient vtn({o.url, o.token_url, o.program, o.client_id, o.client_secret,
                   static_cast<int>(o.timeout_s * 1000.0), 50});
    SignalFile file;
    file.program = o.program;
    if (std::filesystem::exists(o.signal_file)) file = ReadSignalFile(o.signal_file);  // resume its last good signal
    InstallStopSignals();
    SlotReporter reporter(config, state_dir);
    for (int64_t n = 0; (polls == 0 || n < polls) && !StopRequested(); ++n) {
      const auto started = std::chrono::steady_clock::now();
      const bool answered = PollOnce(vtn, o.rules, NowUnixS(), &file);
      WriteSignalFile(o.signal_file, file);
      std::cerr << fmt::format("pev-signals: poll {}: {}, {} events in force, {} refused{}\n", n + 1,
                               answered ? "answered" : "no answer (" + file.last_error + ")", file.events.size(),
                               file.rejected.size(), answered ? "" : " (last good signal kept)");
      for (const RejectedEvent& r : answered ? file.rejected : std::vector<RejectedEvent>{})
        std::cerr << "pev-signals: refused event " << r.id << ": " << r.why << "\n";
      if (!state_dir.empty() && answered) reporter.Step(vtn, file);
      const auto next = started + std::chrono::duration<double>(o.poll_interval_s);
      while ((polls == 0 || n + 1 < polls) && !StopRequested() && std::chrono::steady_clock::now() < next)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << "pev-signals: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pev-signals: " << e.what() << "\n";
    return 1;
  }
}
