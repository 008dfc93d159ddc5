// pev-spy: lcm-spy for our standard LCM event logs (and, with --follow, the live bus). See
// docs/logging.md "pev-spy". Exit codes: 0 clean, 3 damaged but read, 2 bad arguments or unreadable.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "spy/channel_stats.hpp"
#include "spy/spy_types.hpp"
#include "protocol/codec.hpp"
#include "transport/event_log.hpp"
#include "transport/lcm_bus.hpp"

namespace pevsched {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitDamaged = 3;
// A hostile log may hold any number of channel names: the --decode error lists this many.
constexpr size_t kMaxChannelsListed = 50;

// Channel names and strings in a damaged log may be any bytes: print U+FFFD rather than throw.
constexpr auto kReplaceBadUtf8 = nlohmann::json::error_handler_t::replace;

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop = true; }

struct DecodeFilter {
  std::optional<int64_t> horizon;
  std::optional<int32_t> station;
  std::optional<int32_t> iteration_min, iteration_max;
  std::optional<double> time_min_s, time_max_s;
  int64_t limit = -1;  // < 0: no limit
};

// Decodes and prints one message if it passes the filter; counts what it could not decode.
class Decoder {
 public:
  Decoder(DecodeFilter filter, const LcmTypes* extra) : filter_(std::move(filter)), extra_(extra) {}
  bool done() const { return filter_.limit >= 0 && printed_ >= filter_.limit; }
  int64_t undecodable() const { return undecodable_; }

  void Handle(const std::string& channel, int64_t timestamp_us, double t_s, const void* data,
              size_t size) {
    if (done()) return;
    if ((filter_.time_min_s && t_s < *filter_.time_min_s) ||
        (filter_.time_max_s && t_s > *filter_.time_max_s))
      return;
    pev::header_t h;
    bool has_header = false;
    if (!DecodeToJson(data, size, &msg_, &h, extra_, &has_header)) {
      ++undecodable_;
      return;
    }
    // A header filter passes only messages that have a header.
    const bool header_filter = filter_.horizon || filter_.station || filter_.iteration_min || filter_.iteration_max;
    if (header_filter && !has_header) return;
    if ((filter_.horizon && h.horizon_id != *filter_.horizon) ||
        (filter_.station && h.sender_id != *filter_.station) ||
        (filter_.iteration_min && h.iteration < *filter_.iteration_min) ||
        (filter_.iteration_max && h.iteration > *filter_.iteration_max))
      return;
    int64_t hash = 0;
    ReadFingerprint(data, size, &hash);  // cannot fail: DecodeToJson read it
    const nlohmann::json line = {{"channel", channel}, {"type", TypeNameForHash(hash, extra_)},
                                 {"timestamp_us", timestamp_us}, {"t_s", t_s}, {"msg", msg_}};
    std::cout << line.dump(-1, ' ', false, kReplaceBadUtf8) << '\n';
    ++printed_;
  }

 private:
  DecodeFilter filter_;
  const LcmTypes* extra_;
  nlohmann::json msg_;
  int64_t printed_ = 0;
  int64_t undecodable_ = 0;
};

// How the table is made, beside what it reads.
struct TableOptions {
  bool json = false;
  bool lcm_spy_columns = false;
  const LcmTypes* extra = nullptr;  // --types
};

void PrintTable(const ChannelStats& stats, const TableOptions& opt) {
  const auto rows = stats.Rows(opt.lcm_spy_columns);
  const bool json = opt.json;
  if (json) {
    std::cout << RowsToJson(rows).dump(2, ' ', false, kReplaceBadUtf8) << '\n';
  } else {
    std::cout << FormatTable(rows);
  }
  std::cout.flush();
}

int RunLog(const std::string& path, bool resync, const TableOptions& opt, const std::string& decode_channel,
           const DecodeFilter& filter) {
  LogReader reader(path, LogReaderOptions{resync});
  if (!reader.good()) {
    std::cerr << "pev-spy: " << reader.error() << '\n';
    return kExitUsage;
  }
  ChannelStats stats(opt.extra);
  Decoder decoder(filter, opt.extra);
  LogRecord rec;  // reused: its string and vector keep their capacity between events
  int64_t first_us = 0;
  bool have_first = false;
  int64_t damage_seen = 0, skipped_seen = 0;
  bool decode_channel_seen = false;
  std::set<std::string> channels;  // the log's, for the error when --decode names none of them
  for (;;) {
    const bool ok = reader.Next(&rec);
    // Each damaged region shows up as a jump in the counters across one Next().
    if (reader.damage_count() != damage_seen) {
      const int64_t skipped = reader.skipped_bytes() - skipped_seen;
      const int64_t at = (ok ? rec.offset : reader.file_size()) - skipped;
      std::cerr << fmt::format("pev-spy: {}: damage at offset {}, {} bytes skipped{}\n", path, at,
                               skipped, ok ? fmt::format(", resumed at {}", rec.offset) : "");
      damage_seen = reader.damage_count();
      skipped_seen = reader.skipped_bytes();
    }
    if (!ok) break;
    if (!have_first) {
      first_us = rec.timestamp;
      have_first = true;
    }
    if (decode_channel.empty()) {
      // An oversized event holds only its fingerprint: counted at its real size, undecodable.
      stats.Add(rec.channel, rec.timestamp, rec.data.data(), rec.data.size(), rec.oversized ? rec.size : -1);
    } else if (rec.channel != decode_channel) {
      if (channels.size() < kMaxChannelsListed) channels.insert(rec.channel);
    } else {
      decode_channel_seen = true;
      decoder.Handle(rec.channel, rec.timestamp, (static_cast<double>(rec.timestamp) - static_cast<double>(first_us)) * 1e-6,
                     rec.data.data(), rec.data.size());
      if (decoder.done()) break;
    }
  }
  if (decode_channel.empty()) PrintTable(stats, opt);
  if (!decode_channel.empty() && !decode_channel_seen) {
    std::string names;
    for (const std::string& c : channels) names += (names.empty() ? "" : ", ") + c;
    const nlohmann::json quoted = decode_channel;
    std::cerr << fmt::format("pev-spy: --decode {}: no event of {} is on that channel; its channels are: {}{}\n",
                             quoted.dump(-1, ' ', false, kReplaceBadUtf8), path, names.empty() ? "(none)" : names,
                             channels.size() == kMaxChannelsListed ? ", ..." : "");
    return kExitUsage;
  }
  if (decoder.undecodable() > 0)
    std::cerr << fmt::format("pev-spy: {} undecodable messages on {}\n", decoder.undecodable(),
                             decode_channel);
  if (reader.oversized_events() > 0)
    std::cerr << fmt::format("pev-spy: {}: {} event(s) above {} MiB skipped unread (counted undecodable)\n", path,
                             reader.oversized_events(), kMaxEventDataBytes >> 20);
  if (reader.damaged()) {
    std::cerr << fmt::format("pev-spy: {}: damaged ({}); {} events read, {} damaged regions, {} "
                             "bytes skipped{}\n",
                             path, reader.error(), reader.events_read(), reader.damage_count(),
                             reader.skipped_bytes(), resync ? "" : " (--resync reads past damage)");
    return kExitDamaged;
  }
  return kExitOk;
}

int RunFollow(const std::string& url, const TableOptions& opt, const std::string& decode_channel,
              const DecodeFilter& filter, double duration_s) {
  LcmBus bus(url);
  if (!bus.good()) {
    std::cerr << "pev-spy: cannot open LCM at '" << bus.url() << "'\n";
    return kExitUsage;
  }
  ChannelStats stats(opt.extra);
  Decoder decoder(filter, opt.extra);
  const auto start = std::chrono::steady_clock::now();
  int64_t first_us = -1;
  bus.Subscribe(decode_channel.empty() ? ".*" : decode_channel, [&](const ReceivedMessage& m) {
    if (first_us < 0) first_us = m.receive_utime;
    if (decode_channel.empty()) {
      stats.Add(m.channel, m.receive_utime, m.data, m.size);
    } else {
      decoder.Handle(m.channel, m.receive_utime,
                     (static_cast<double>(m.receive_utime) - static_cast<double>(first_us)) * 1e-6, m.data, m.size);
      std::cout.flush();  // one line at a time for pipes
    }
  });
  const bool tty = isatty(STDOUT_FILENO) != 0 && !opt.json;
  auto next_refresh = start + std::chrono::seconds(1);
  while (!g_stop && !decoder.done()) {
    const auto now = std::chrono::steady_clock::now();
    if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
    if (bus.Handle(100) < 0) {
      std::cerr << "pev-spy: LCM transport error\n";
      return kExitUsage;
    }
    if (tty && decode_channel.empty() && now >= next_refresh) {
      std::cout << "\033[H\033[2J";  // clear the terminal, as lcm-spy redraws its table
      PrintTable(stats, opt);  // not --json: tty says so
      next_refresh += std::chrono::seconds(1);
    }
  }
  if (decode_channel.empty()) PrintTable(stats, opt);
  return kExitOk;
}

}  // namespace
}  // namespace pevsched

int main(int argc, char** argv) {
  using namespace pevsched;
  CLI::App app{"pev-spy: lcm-spy style inspector of pevsched LCM event logs"};
  std::string log_path, decode_channel, lcm_url, types_dir;
  bool resync = false, follow = false;
  TableOptions table;
  double duration_s = 0;
  DecodeFilter filter;
  app.add_option("LOG", log_path, "LCM event log (e.g. OUT/horizon_K.lcmlog)");
  app.add_flag("--json", table.json, "print the table as JSON");
  app.add_flag("--lcm-spy-columns", table.lcm_spy_columns,
               "Hz, 1/Hz, jitter (max - min interval) and bandwidth over lcm-spy's 1 s windows");
  app.add_option("--types", types_dir, "also decode the types of every .lcm file in DIR (read at run time)");
  app.add_flag("--resync", resync, "skip past damage to the next well-framed event");
  CLI::Option* decode =
      app.add_option("--decode", decode_channel, "print each message on CHANNEL as a JSON line (a channel of LOG)");
  // The filters act on --decode's lines only: without it they would be ignored, silently.
  app.add_option("--horizon", filter.horizon, "--decode: header.horizon_id")->needs(decode);
  app.add_option("--station", filter.station, "--decode: header.sender_id")->needs(decode);
  app.add_option("--iteration-min", filter.iteration_min, "--decode: lowest header.iteration")->needs(decode);
  app.add_option("--iteration-max", filter.iteration_max, "--decode: highest header.iteration")->needs(decode);
  app.add_option("--time-min-s", filter.time_min_s, "--decode: seconds after the first event")->needs(decode);
  app.add_option("--time-max-s", filter.time_max_s, "--decode: seconds after the first event")->needs(decode);
  app.add_option("--limit", filter.limit, "--decode: print at most N messages")
      ->check(CLI::NonNegativeNumber)
      ->needs(decode);
  app.add_flag("--follow", follow, "inspect the live bus instead of a log");
  app.add_option("--lcm-url", lcm_url, "--follow: LCM URL (default: $LCM_DEFAULT_URL)");
  app.add_option("--duration-s", duration_s, "--follow: stop after this long (0: at SIGINT)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
    if (follow == !log_path.empty())
      throw CLI::ValidationError("give either LOG or --follow (not both)");
    if (!follow && (!lcm_url.empty() || duration_s > 0))
      throw CLI::ValidationError("--lcm-url and --duration-s need --follow");
    if (table.lcm_spy_columns && !decode_channel.empty())
      throw CLI::ValidationError("--lcm-spy-columns is for the table, not --decode");
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // one code for every argument error, whatever CLI11's own numbering
  }
  LcmTypes extra;
  if (!types_dir.empty()) {
    std::string error;
    if (!extra.LoadDirectory(types_dir, &error)) {
      std::cerr << "pev-spy: --types: " << error << '\n';
      return kExitUsage;
    }
    table.extra = &extra;
  }
  try {
    if (follow) {
      std::signal(SIGINT, OnSignal);
      std::signal(SIGTERM, OnSignal);
      return RunFollow(lcm_url, table, decode_channel, filter, duration_s);
    }
    return RunLog(log_path, resync, table, decode_channel, filter);
  } catch (const std::exception& e) {
    // Never a crash: e.g. an LCM regex error or bad_alloc ends with a message and code 2.
    std::cerr << "pev-spy: " << e.what() << '\n';
    return 2;
  }
}
