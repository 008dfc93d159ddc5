// pev-record: a minimal LCM recorder. Writes every message whose channel matches a regex into
// a standard LCM event log (readable by lcm-logplayer and lcm::LogFile) until SIGINT/SIGTERM or
// --duration-s. The receive thread only copies messages into a queue, so a slow disk never
// stalls LCM's receive path; a writer thread writes and flushes each batch.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "transport/event_log.hpp"
#include "io/stop_signal.hpp"
#include "fleet/fleet_groups.hpp"

namespace {

enum class ExitCode { kOk = 0, kFailure = 1, kBadInput = 2 };
int Exit(ExitCode c) { return static_cast<int>(c); }

struct Item {
  std::string channel;
  int64_t utime = 0;
  std::vector<uint8_t> data;
};

class WriteQueue {
 public:
  void Push(Item item) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      items_.push_back(std::move(item));
      max_depth_ = std::max(max_depth_, items_.size());
    }
    cv_.notify_one();
  }
  void Finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_one();
  }
  // Everything queued so far; empty once Finish() was called and the queue has drained.
  std::deque<Item> Take() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return !items_.empty() || done_; });
    std::deque<Item> batch;
    batch.swap(items_);
    return batch;
  }
  size_t max_depth() {
    std::lock_guard<std::mutex> lock(mutex_);
    return max_depth_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Item> items_;
  size_t max_depth_ = 0;
  bool done_ = false;
};

struct WriterResult {
  std::map<std::string, int64_t> per_channel;
  int64_t total = 0;
  bool ok = true;
};

void WriterLoop(WriteQueue* queue, pevsched::LogWriter* log, WriterResult* result) {
  for (;;) {
    std::deque<Item> batch = queue->Take();
    if (batch.empty()) break;
    for (const Item& item : batch) {
      if (!log->Write(item.channel, item.utime, item.data.data(), item.data.size())) {
        result->ok = false;
        continue;
      }
      ++result->per_channel[item.channel];
      ++result->total;
    }
    if (!log->Flush()) result->ok = false;
  }
  if (!log->Close()) result->ok = false;
}

std::string Summary(const WriterResult& r, double seconds, const std::string& path,
                    size_t max_depth) {
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.2f", seconds);
  std::string s = "pev-record: " + std::to_string(r.total) + " messages in " + secs + " s to " +
                  path + " (max queue " + std::to_string(max_depth) + ")";
  std::string sep = ": ";
  for (const auto& [channel, n] : r.per_channel) {
    s += sep + channel + " " + std::to_string(n);
    sep = ", ";
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pev-record: record LCM traffic into a standard LCM event log"};
  std::string url, channel = ".*", out;
  double duration_s = 0;
  int queue_capacity = 10000, fleet_agents = 0;
  app.add_option("--url", url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  app.add_option("--fleet-agents", fleet_agents,
                 "also join the per-agent groups of a fleet of this many agents (stations + 1) "
                 "on the --url's later ports (README \"Fleet\")")
      ->check(CLI::NonNegativeNumber);
  app.add_option("-c,--channel", channel, "channel regex, anchored as LCM does")
      ->capture_default_str();
  app.add_option("-o,--out", out, "log file to write (overwritten)")->required();
  app.add_option("--duration-s", duration_s, "stop after this many seconds (0: at SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--queue-capacity", queue_capacity, "LCM messages queued per subscription")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : Exit(ExitCode::kBadInput);
  }

  pevsched::InstallStopSignals();
  pevsched::LcmBusOptions options;
  options.queue_capacity = queue_capacity;
  pevsched::AgentBus opened = pevsched::OpenRecorderBus(url, fleet_agents, options);
  const std::string shown = pevsched::ResolveLcmUrl(url);
  if (!opened.good) {
    std::fprintf(stderr, "pev-record: cannot open LCM '%s' (no multicast route? try: ip route "
                 "add 224.0.0.0/4 dev lo)\n", shown.c_str());
    return Exit(ExitCode::kFailure);
  }
  pevsched::Bus& bus = *opened.bus;
  pevsched::LogWriter log(out);
  if (!log.good()) {
    std::fprintf(stderr, "pev-record: %s\n", log.error().c_str());
    return Exit(ExitCode::kFailure);
  }

  WriteQueue queue;
  try {
    bus.Subscribe(channel, [&queue](const pevsched::ReceivedMessage& m) {
      const auto* bytes = static_cast<const uint8_t*>(m.data);
      queue.Push({m.channel, m.receive_utime, std::vector<uint8_t>(bytes, bytes + m.size)});
    });
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "pev-record: --channel: %s\n", e.what());
    return Exit(ExitCode::kBadInput);
  }
  WriterResult result;
  std::thread writer(WriterLoop, &queue, &log, &result);
  // Scripts and tests wait for this line: from here on nothing matching is missed.
  std::fprintf(stderr, "pev-record: recording '%s' from %s (%d groups) to %s\n", channel.c_str(),
               shown.c_str(), opened.groups_joined, out.c_str());

  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::duration<double>(duration_s);
  int transport_errors = 0;
  while (!pevsched::StopRequested() && (duration_s <= 0 || std::chrono::steady_clock::now() < deadline)) {
    if (bus.Handle(100) < 0 && !pevsched::StopRequested()) {
      ++transport_errors;  // EINTR from a signal lands here too; the loop condition decides
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  while (bus.Handle(0) > 0) {
  }  // what already arrived is recorded too
  queue.Finish();
  writer.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%s\n", Summary(result, seconds, out, queue.max_depth()).c_str());
  if (!result.ok) {
    std::fprintf(stderr, "pev-record: writing failed: %s\n", log.error().c_str());
    return Exit(ExitCode::kFailure);
  }
  if (transport_errors > 0)
    std::fprintf(stderr, "pev-record: %d LCM receive errors\n", transport_errors);
  return Exit(ExitCode::kOk);
}
