// pev-logger against LCM's own lcm-logger (/usr/bin/lcm-logger, Debian's 1.3.1), both started
// with the same arguments on the same bus: the same file name, and the same events in it
// (channel and payload, in order), LCM_SELF_TEST aside (pev-logger leaves it out by default).
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <thread>
#include <utility>

#include "logger_harness.hpp"
#include "protocol/codec.hpp"
#include "transport/lcm_bus.hpp"
#include "transport/messages.hpp"

namespace pevsched::logger_test {
namespace {

using Events = std::vector<std::pair<std::string, std::vector<uint8_t>>>;

// While a logger writes, the file may end inside an event: only a finished file must be intact.
Events Read(const std::string& path, const std::string& prefix, bool finished = false) {
  Events e;
  LogReader r(path);
  LogRecord rec;
  while (r.Next(&rec))
    if (rec.channel.rfind(prefix, 0) == 0) e.emplace_back(rec.channel, rec.data);
  if (finished) {
    EXPECT_FALSE(r.damaged()) << path;
  }
  return e;
}

// The one file a logger wrote into dir (its name is the logger's choice).
std::string OnlyFile(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().string());
  EXPECT_EQ(files.size(), 1u) << dir;
  return files.empty() ? "" : files.front();
}

TEST(LcmLoggerCompat, SameArgumentsSameFileNameAndEvents) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  const std::string stock = "/usr/bin/lcm-logger";
  ASSERT_TRUE(fs::exists(stock)) << "install liblcm-bin";
  const ScratchDir dir("logger_compat");
  fs::create_directories(dir / "lcm");
  fs::create_directories(dir / "pev");
  const std::string url = UdpmUrl(7875);
  const std::string prefix = Unique("CMP");
  // No FILE (the default name), -v -c: everything but the prefix's FLUX channel. (--lcm-url=,
  // not -l: Debian's 1.3.1 documents -l but its getopt string lacks it; upstream fixed that.)
  const std::string args = " --lcm-url='" + url + "' -v -c '" + prefix + "_FLUX'";
  // LoggerRun: a failed ASSERT leaves no recorder running.
  LoggerRun lcm_run(Spawn({"/bin/sh", "-c", "cd '" + (dir / "lcm").string() + "' && exec " + stock + args}), "");
  LoggerRun pev_run(Spawn({"/bin/sh", "-c", "cd '" + (dir / "pev").string() + "' && exec " + PevLogger() + args}), "");
  const Child &lcm = lcm_run.child, &pev = pev_run.child;
  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << kRouteHint;
  // lcm-logger says nothing once subscribed: ping until both have recorded one ping.
  const auto has_ping = [&](const fs::path& d) {
    for (const auto& e : fs::directory_iterator(d))
      if (!Read(e.path().string(), prefix + "_PING").empty()) return true;
    return false;
  };
  const auto ping = Encode(MakeFlux());
  for (int i = 0; i < 200 && !(has_ping(dir / "lcm") && has_ping(dir / "pev")); ++i) {
    ASSERT_TRUE(bus.Publish(prefix + "_PING", ping.data(), ping.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(has_ping(dir / "lcm") && has_ping(dir / "pev")) << kRouteHint;
  const auto g = Encode(MakeGradient()), f = Encode(MakeFlux()), p = Encode(MakePlan());
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(bus.Publish(prefix + "_GRADIENT", g.data(), g.size()));
    ASSERT_TRUE(bus.Publish(prefix + "_FLUX", f.data(), f.size()));
    ASSERT_TRUE(bus.Publish(prefix + "_PLAN", p.data(), p.size()));
    // Slowly: LCM 1.3.1 queues 30 messages per subscription and drops the rest silently, and
    // lcm-logger does not raise that (pev-logger does, docs/fleet.md "LCM transport").
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const std::string lcm_file = OnlyFile(dir / "lcm"), pev_file = OnlyFile(dir / "pev");
  const auto done = [&](const std::string& file) { return Read(file, prefix + "_PLAN").size() >= 100; };
  // lcm-logger flushes only when a later event arrives: keep pinging until both have it all.
  for (int i = 0; i < 200 && !(done(lcm_file) && done(pev_file)); ++i) {
    ASSERT_TRUE(bus.Publish(prefix + "_PING", ping.data(), ping.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (const Child& c : {lcm, pev}) {
    ::kill(c.pid, SIGINT);
    EXPECT_EQ(WaitExit(c.pid, 20000), 0);
  }
  EXPECT_EQ(fs::path(pev_file).filename(), fs::path(lcm_file).filename());  // lcmlog-DATE.00
  // The pings aside: the two loggers started at slightly different times.
  const auto drop_pings = [&](Events e) {
    std::erase_if(e, [&](const auto& ev) { return ev.first == prefix + "_PING"; });
    return e;
  };
  const Events from_lcm = drop_pings(Read(lcm_file, prefix + "_", true));
  const Events from_pev = drop_pings(Read(pev_file, prefix + "_", true));
  ASSERT_EQ(from_lcm.size(), 200u) << "lcm-logger lost messages? " << kRouteHint;
  EXPECT_TRUE(from_pev == from_lcm) << from_pev.size() << " events against lcm-logger's " << from_lcm.size();
  for (const auto& [channel, data] : from_pev) EXPECT_NE(channel, prefix + "_FLUX");
  // lcm-logger keeps LCM_SELF_TEST (this test's bus sent none: it never subscribed); pev-logger
  // would leave it out (PevLogger.InvertedChannelsAndNoSelfTestByDefault).
}

}  // namespace
}  // namespace pevsched::logger_test
