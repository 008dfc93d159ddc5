#include "logger/logger_cli.hpp"

#include <cstdio>

#include <CLI/CLI.hpp>

#include "logger/disk_quota.hpp"

namespace pevsched::logger {
namespace {

std::optional<int> Bad(const std::string& message) {
  std::fprintf(stderr, "pev-logger: %s\n", message.c_str());
  return 2;
}

// Strings and counts the options are read into before they are checked and translated.
struct RawLoggerArgs {
  std::string file, quota;
  int lean_every = 0, lean_tail = LeanOptions{}.tail;
};

// lcm-logger's flags and ours, bound to *o and *raw.
void AddLoggerOptions(CLI::App& app, LoggerOptions* o, RawLoggerArgs* raw) {
  std::string& file = raw->file;
  std::string& quota = raw->quota;
  int& lean_every = raw->lean_every;
  int& lean_tail = raw->lean_tail;
  app.add_option("FILE", file, "log file; default lcmlog-%Y-%m-%d with -s and -i (lcmlog-DATE.NN)");
  app.add_option("-c,--channel", o->channel, "record channels matching this regex (anchored)")
      ->capture_default_str();
  app.add_option("-l,--lcm-url", o->url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  app.add_flag("-v,--invert-channels", o->invert, "record every channel that -c does not match");
  app.add_flag("-f,--force", o->naming.force, "overwrite an existing FILE");
  app.add_flag("-s,--strftime", o->naming.strftime, "format FILE with strftime");
  app.add_flag("-i,--increment", o->naming.increment,
               "append .NN to FILE, the first number whose file does not exist");
  app.add_flag("-a,--append", o->naming.append, "append events to an existing FILE");
  app.add_option("--split-mb", o->split_mb, "start a new file (next .NN) past this size; needs -i")
      ->check(CLI::PositiveNumber);
  app.add_option("-m,--max-unwritten-mb", o->max_unwritten_mb,
                 "received but unwritten messages held before dropping (and counting) new ones")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("-q,--quiet", o->quiet, "print errors only (no start line, no summary line)");
  app.add_option("--disk-quota", quota,
                 "free space to leave on the log's disk: refuse to start below it, stop when "
                 "reached (e.g. 10GB, 50G, 0.05TiB)");
  app.add_option("--flush-interval", o->flush_interval_ms, "flush at least this often, ms")
      ->check(CLI::Range(1, 3600000))
      ->capture_default_str();
  app.add_option("--fleet-agents", o->fleet_agents,
                 "also join the per-agent groups of a fleet of this many agents (stations + 1) "
                 "on the URL's later ports (docs/fleet.md \"Fleet (one horizon over LCM)\")")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--queue-capacity", o->queue_capacity, "messages LCM queues per subscription")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--duration-s", o->duration_s, "stop after this many seconds (0: at a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--summary", o->summary, "write the run summary as JSON to this file");
  app.add_option("--lean", lean_every,
                 "lean log: of per-iteration traffic keep every K-th iteration and the last "
                 "--lean-tail ones of each horizon (docs/logging.md \"pev-logger\")")
      ->check(CLI::PositiveNumber);
  app.add_option("--lean-tail", lean_tail, "with --lean: the last iterations kept in full")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--self-test", o->self_test, "record LCM_SELF_TEST too (left out by default)");
}

// The translation of what was parsed into *o, and the combinations that are refused.
std::optional<int> FinishLoggerOptions(const CLI::App& app, const RawLoggerArgs& raw, LoggerOptions* o) {
  const std::string& file = raw.file;
  const std::string& quota = raw.quota;
  const int lean_every = raw.lean_every, lean_tail = raw.lean_tail;
  if (file.empty()) {
    // As lcm-logger: no FILE means a dated name that never overwrites.
    o->naming.file = kDefaultLogName;
    o->naming.strftime = o->naming.increment = true;
  } else {
    o->naming.file = file;
  }
  if (o->split_mb > 0 && !o->naming.increment)
    return Bad("--split-mb needs -i/--increment (each split file gets the next .NN)");
  if (o->naming.force && o->naming.append) return Bad("-f/--force and -a/--append exclude each other");
  if (!quota.empty()) {
    const auto bytes = ParseDiskSize(quota);
    if (!bytes) return Bad("--disk-quota: expected a size with a unit (e.g. 10GB, 50G, 0.05TiB), got '" + quota + "'");
    o->disk_quota = *bytes;
  }
  if (app.count("--lean-tail") && lean_every == 0) return Bad("--lean-tail needs --lean K");
  if (lean_every > 0) o->lean = LeanOptions{lean_every, lean_tail};
  return std::nullopt;
}

}  // namespace

std::optional<int> ParseLoggerArgs(int argc, const char* const* argv, LoggerOptions* o) {
  CLI::App app{"pev-logger: record LCM traffic into standard LCM event logs, with lcm-logger's "
               "flags (docs/logging.md \"pev-logger\")"};
  RawLoggerArgs raw;
  AddLoggerOptions(app, o, &raw);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return FinishLoggerOptions(app, raw, o);
}

}  // namespace pevsched::logger
