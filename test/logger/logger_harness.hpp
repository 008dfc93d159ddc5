#pragma once
// pev-logger as a real process: start it, wait until it records, stop it with SIGINT, read its
// summary and logs back, with test/support's process helpers.
#include <signal.h>
#include <sys/wait.h>

#include <cstdio>
#include <map>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "transport/event_log.hpp"
#include "support/files.hpp"
#include "support/paths.hpp"
#include "support/process.hpp"
#include "support/run.hpp"
#include "support/scratch.hpp"

namespace pevsched::logger_test {

namespace fs = std::filesystem;
using namespace pevsched::testing;

inline std::string PevLogger() { return Tool("pev-logger"); }

struct EventCount {
  int64_t events = 0;
  bool damaged = false;
};

inline EventCount CountEvents(const std::string& path) {
  LogReader r(path);
  LogRecord rec;
  EventCount c;
  while (r.Next(&rec)) ++c.events;
  c.damaged = r.damaged() || !r.good();
  return c;
}

// Events in every file under dir.
inline int64_t CountEventsIn(const fs::path& dir) {
  int64_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) n += CountEvents(e.path().string()).events;
  return n;
}

// Events per channel of a log, which must read undamaged.
inline std::map<std::string, int64_t> ChannelCounts(const std::string& path) {
  std::map<std::string, int64_t> n;
  LogReader r(path);
  EXPECT_TRUE(r.good()) << r.error();
  LogRecord rec;
  while (r.Next(&rec)) ++n[rec.channel];
  EXPECT_FALSE(r.damaged()) << path << ": " << r.error();
  return n;
}

// Kills the logger if a test ends (a failed ASSERT) without stopping it, so no recorder is left
// running. Only a still-running child of ours is killed: waitpid() refuses any other pid.
struct LoggerRun {
  LoggerRun(Child c, std::string summary) : child(c), summary_path(std::move(summary)) {}
  LoggerRun(const LoggerRun&) = delete;
  LoggerRun& operator=(const LoggerRun&) = delete;
  ~LoggerRun() {
    if (child.pid > 0 && ::waitpid(child.pid, nullptr, WNOHANG) == 0) {
      ::kill(child.pid, SIGKILL);
      ::waitpid(child.pid, nullptr, 0);
    }
  }
  Child child;
  std::string summary_path;
};

inline LoggerRun StartLogger(const std::vector<std::string>& args, const fs::path& summary) {
  std::vector<std::string> argv = {PevLogger(), "--summary", summary.string(),
                                   "--flush-interval", "20"};
  argv.insert(argv.end(), args.begin(), args.end());
  const Child child = Spawn(argv);
  std::string err;
  EXPECT_TRUE(WaitForLine(child.err_fd, "recording", 10000, &err)) << "pev-logger: " << err;
  return LoggerRun(child, summary.string());
}

// Waits until `ready()` (the log holds what was sent), then stops the logger as a user would.
template <class Ready>
nlohmann::json StopLogger(LoggerRun& run, Ready ready) {
  for (int i = 0; i < 200 && !ready(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(::kill(run.child.pid, SIGINT), 0);
  const int code = WaitExit(run.child.pid, 20000);
  const std::string out = ReadAll(run.child.out_fd);
  EXPECT_EQ(code, 0) << ReadAll(run.child.err_fd);
  EXPECT_NE(out.find("pev-logger: "), std::string::npos) << out;
  std::ifstream in(run.summary_path);
  EXPECT_TRUE(in.good()) << run.summary_path;
  if (!in.good()) return {};
  return nlohmann::json::parse(in);
}

}  // namespace pevsched::logger_test
