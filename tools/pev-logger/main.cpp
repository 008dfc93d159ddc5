// pev-logger: the full LCM recorder (DESIGN §6). Records channels matching --channel and not
// --exclude into standard LCM event logs, rotated by size, and reports what it recorded and
// what was lost: queue overflows here, and gaps in our types' sequence numbers upstream.
// The receive thread (main) only filters and copies into a bounded queue; the writer thread
// writes, flushes, rotates and counts, so a slow disk never stalls LCM's receive path.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <deque>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "logger/path_pattern.hpp"
#include "logger/rotating_log.hpp"
#include "logger/run_stats.hpp"
#include "logger/write_queue.hpp"
#include "io/stop_signal.hpp"
#include "fleet/fleet_groups.hpp"

namespace {

using namespace pevsched::logger;
using Clock = std::chrono::steady_clock;

enum class ExitCode { kOk = 0, kFailure = 1, kBadInput = 2 };
int Exit(ExitCode c) { return static_cast<int>(c); }

struct Options {
  std::string url, channel = ".*", exclude, out, summary;
  int fleet_agents = 0;
  double rotate_mb = 0, duration_s = 0;
  int flush_interval_ms = 100;
  int queue_capacity = 200000;
};

struct WriterResult {
  RunStats stats;
  bool ok = true;
  std::string error;
};

void WriterLoop(WriteQueue* queue, RotatingLog* log, int flush_ms, WriterResult* r,
                std::atomic<bool>* failed) {
  const auto interval = std::chrono::milliseconds(flush_ms);
  auto last_flush = Clock::now();
  std::deque<Item> batch;
  bool finished = false;
  while (!finished) {
    queue->Take(interval, &batch, &finished);
    for (const Item& item : batch) {
      if (r->ok && !log->Write(item.channel, item.utime, item.data.data(), item.data.size())) {
        r->ok = false;
        r->error = log->error();
        failed->store(true);
      }
      if (r->ok) r->stats.Add(item.channel, item.data.data(), item.data.size());
    }
    if (r->ok && Clock::now() - last_flush >= interval) {
      if (!log->Flush()) {
        r->ok = false;
        r->error = log->error();
        failed->store(true);
      }
      last_flush = Clock::now();
    }
  }
  if (!log->Close() && r->ok) {
    r->ok = false;
    r->error = log->error();
  }
}

std::string SummaryLine(const RunStats& s, double seconds, size_t files, int64_t drops,
                        size_t max_depth) {
  std::string line = fmt::format(
      "pev-logger: {} messages, {} bytes in {:.2f} s to {} file(s) (max queue {}, queue drops {}, "
      "seq gaps {}, duplicates {})",
      s.messages(), s.bytes(), seconds, files, max_depth, drops, s.seq_gaps(), s.duplicates());
  std::string sep = ": ";
  for (const auto& [channel, c] : s.channels()) {
    line += fmt::format("{}{} {}", sep, channel, c.messages);
    sep = ", ";
  }
  return line;
}

bool WriteSummary(const std::string& path, const nlohmann::json& j) {
  std::ofstream f(path, std::ios::trunc);
  f << j.dump(2) << '\n';
  f.close();
  return static_cast<bool>(f);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pev-logger: record LCM traffic into rotated standard LCM event logs"};
  Options o;
  app.add_option("--lcm-url", o.url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  app.add_option("--fleet-agents", o.fleet_agents,
                 "also join the per-agent groups of a fleet of this many agents (stations + 1) "
                 "on the URL's later ports (README \"Fleet\")")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--channel", o.channel, "record channels matching this regex (anchored)")
      ->capture_default_str();
  app.add_option("--exclude", o.exclude, "do not record channels matching this regex (anchored)");
  app.add_option("--out", o.out, "path pattern: strftime fields and {n}, the rotation index")
      ->required();
  app.add_option("--rotate-mb", o.rotate_mb, "start a new file past this size (0: never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--flush-interval-ms", o.flush_interval_ms, "flush at least this often")
      ->check(CLI::Range(1, 3600000))
      ->capture_default_str();
  app.add_option("--duration-s", o.duration_s, "stop after this many seconds (0: at a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--queue-capacity", o.queue_capacity,
                 "messages held between receive and writer thread (and per LCM subscription)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--summary", o.summary, "write the run summary as JSON to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : Exit(ExitCode::kBadInput);
  }
  if (o.rotate_mb > 0 && !HasRotationIndex(o.out)) {
    std::fprintf(stderr, "pev-logger: --out needs {n} when --rotate-mb is set\n");
    return Exit(ExitCode::kBadInput);
  }
  std::regex exclude;
  try {
    if (!o.exclude.empty()) exclude = std::regex(o.exclude);
  } catch (const std::regex_error& e) {
    std::fprintf(stderr, "pev-logger: --exclude: %s\n", e.what());
    return Exit(ExitCode::kBadInput);
  }

  pevsched::InstallStopSignals();
  pevsched::LcmBusOptions bus_options;
  bus_options.queue_capacity = o.queue_capacity;
  pevsched::AgentBus opened = pevsched::OpenRecorderBus(o.url, o.fleet_agents, bus_options);
  const std::string shown = pevsched::ResolveLcmUrl(o.url);
  if (!opened.good) {
    std::fprintf(stderr, "pev-logger: cannot open LCM '%s' (no multicast route? try: ip route "
                 "add 224.0.0.0/4 dev lo)\n", shown.c_str());
    return Exit(ExitCode::kFailure);
  }
  pevsched::Bus& bus = *opened.bus;
  RotatingLog log(o.out, static_cast<int64_t>(o.rotate_mb * 1024 * 1024));
  if (!log.Open()) {
    std::fprintf(stderr, "pev-logger: %s\n", log.error().c_str());
    return Exit(ExitCode::kFailure);
  }

  WriteQueue queue(static_cast<size_t>(o.queue_capacity));
  // std::regex is slow; a fleet uses a handful of channel names, so decide once per name.
  std::unordered_map<std::string, bool> excluded;
  const bool has_exclude = !o.exclude.empty();
  try {
    bus.Subscribe(o.channel, [&](const pevsched::ReceivedMessage& m) {
      if (has_exclude) {
        auto it = excluded.find(m.channel);
        if (it == excluded.end())
          it = excluded.emplace(m.channel, std::regex_match(m.channel, exclude)).first;
        if (it->second) return;
      }
      const auto* bytes = static_cast<const uint8_t*>(m.data);
      queue.Push({m.channel, m.receive_utime, std::vector<uint8_t>(bytes, bytes + m.size)});
    });
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "pev-logger: --channel: %s\n", e.what());
    return Exit(ExitCode::kBadInput);
  }
  WriterResult result;
  std::atomic<bool> failed{false};
  std::thread writer(WriterLoop, &queue, &log, o.flush_interval_ms, &result, &failed);
  // Scripts and tests wait for this line: from here on nothing matching is missed.
  std::fprintf(stderr, "pev-logger: recording '%s' from %s (%d groups) to %s\n", o.channel.c_str(),
               shown.c_str(), opened.groups_joined, log.files().front().c_str());

  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration<double>(o.duration_s);
  int64_t lcm_errors = 0;
  while (!pevsched::StopRequested() && !failed.load() && (o.duration_s <= 0 || Clock::now() < deadline)) {
    if (bus.Handle(100) < 0 && !pevsched::StopRequested()) {
      ++lcm_errors;  // EINTR from a signal lands here too; the loop condition decides
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  while (!failed.load() && bus.Handle(0) > 0) {
  }  // what already arrived is recorded too
  queue.Finish();
  writer.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();

  const int64_t drops = queue.drops();
  std::printf("%s\n", SummaryLine(result.stats, seconds, log.files().size(), drops,
                                  queue.max_depth()).c_str());
  std::fflush(stdout);
  int code = Exit(ExitCode::kOk);
  if (!result.ok) {
    std::fprintf(stderr, "pev-logger: writing failed: %s\n", result.error.c_str());
    code = Exit(ExitCode::kFailure);
  }
  if (lcm_errors > 0) std::fprintf(stderr, "pev-logger: %ld LCM receive errors\n", lcm_errors);
  if (!o.summary.empty()) {
    nlohmann::json j = result.stats.ToJson();
    j["seconds"] = seconds;
    j["files"] = log.files();
    j["queue_drops"] = drops;
    j["queue_max_depth"] = queue.max_depth();
    j["lcm_errors"] = lcm_errors;
    j["ok"] = result.ok;
    if (!WriteSummary(o.summary, j)) {
      std::fprintf(stderr, "pev-logger: cannot write --summary %s\n", o.summary.c_str());
      code = Exit(ExitCode::kFailure);
    }
  }
  return code;
}
