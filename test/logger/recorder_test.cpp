// pev-logger as a real process on udpm: everything recorded, sequence gaps counted exactly,
// channel filters, size rotation into complete logs, bad arguments.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <set>
#include <thread>

#include "logger_harness.hpp"
#include "transport/codec.hpp"
#include "transport/lcm_bus.hpp"
#include "transport/messages.hpp"

namespace pevsched::logger_test {
namespace {

using Bytes = std::vector<uint8_t>;

// Publishes in bursts with short pauses, as a fleet does, so the test measures the logger, not
// the loopback socket buffer.
void Publish(LcmBus& bus, const std::string& channel, const Bytes& data, int i) {
  ASSERT_TRUE(bus.Publish(channel, data.data(), data.size())) << kRouteHint;
  if (i % 50 == 49) std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

std::map<std::string, int64_t> ChannelsIn(const std::string& path) {
  std::map<std::string, int64_t> n;
  LogReader r(path);
  LogRecord rec;
  while (r.Next(&rec)) ++n[rec.channel];
  return n;
}

TEST(PevLogger, RecordsEveryMessageWithNoGaps) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  ASSERT_TRUE(fs::exists(PevLogger())) << PevLogger();
  const ScratchDir dir("logger_all");
  const std::string log = (dir / "all.lcmlog").string();
  const std::string url = UdpmUrl(7871);
  const std::string prefix = Unique("LG");
  LoggerRun run = StartLogger({"--lcm-url", url, "--channel", prefix + "_.*", "--out", log},
                        dir / "summary.json");
  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << kRouteHint;
  std::vector<std::pair<std::string, Bytes>> sent;
  constexpr int kN = 600;
  for (int i = 0; i < kN; ++i) {
    // Three senders on GRADIENT, one on FLUX, consecutive seq per (channel, sender).
    const bool grad = i % 2 == 0;
    const std::string channel = prefix + (grad ? "_GRADIENT" : "_FLUX");
    pev::flux_t f = MakeFlux();
    f.header.seq = i / 2;
    const Bytes data = grad ? Encode(MakeGradient(i / 2 % 3, i, i / 6)) : Encode(f);
    sent.emplace_back(channel, data);
    Publish(bus, channel, data, i);
  }
  const auto j = StopLogger(run, [&] { return CountEvents(log).events >= kN; });
  std::vector<std::pair<std::string, Bytes>> got;
  LogReader r(log);
  LogRecord rec;
  while (r.Next(&rec)) got.emplace_back(rec.channel, rec.data);
  EXPECT_FALSE(r.damaged()) << r.error();
  ASSERT_EQ(got.size(), sent.size()) << kRouteHint;
  EXPECT_TRUE(got == sent);
  EXPECT_EQ(j["messages"], kN);
  EXPECT_EQ(j["seq_gaps"], 0);
  EXPECT_EQ(j["duplicates"], 0);
  EXPECT_EQ(j["queue_drops"], 0);
  EXPECT_EQ(j["channels"][prefix + "_GRADIENT"]["messages"], kN / 2);
  EXPECT_EQ(j["channels"][prefix + "_FLUX"]["tracked"], kN / 2);
  EXPECT_EQ(j["files"], nlohmann::json::array({log}));
}

TEST(PevLogger, CountsExactlyTheSequenceHoles) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  const ScratchDir dir("logger_gaps");
  const std::string log = (dir / "gaps.lcmlog").string();
  const std::string url = UdpmUrl(7872);
  const std::string channel = Unique("GAP") + "_GRADIENT";
  LoggerRun run = StartLogger({"--lcm-url", url, "--channel", channel, "--out", log},
                        dir / "summary.json");
  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << kRouteHint;
  const std::set<int64_t> holes1 = {3, 10, 11, 12, 57}, holes2 = {1, 98};
  int sent = 0;
  for (int64_t seq = 0; seq < 100; ++seq) {
    if (!holes1.count(seq)) Publish(bus, channel, Encode(MakeGradient(1, 0, seq)), sent++);
    if (!holes2.count(seq)) Publish(bus, channel, Encode(MakeGradient(2, 0, seq)), sent++);
  }
  const auto j = StopLogger(run, [&] { return CountEvents(log).events >= sent; });
  EXPECT_EQ(j["messages"], sent) << kRouteHint;
  EXPECT_EQ(j["seq_gaps"], holes1.size() + holes2.size());
  EXPECT_EQ(j["channels"][channel]["seq_gaps"], 7);
}

TEST(PevLogger, ChannelAndExcludeFilters) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  const ScratchDir dir("logger_filter");
  const std::string log = (dir / "f.lcmlog").string();
  const std::string url = UdpmUrl(7873);
  const std::string prefix = Unique("FLT");
  LoggerRun run = StartLogger({"--lcm-url", url, "--channel", prefix + "_.*", "--exclude",
                         prefix + "_(FLUX|PLAN)", "--out", log},
                        dir / "summary.json");
  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << kRouteHint;
  const Bytes g = Encode(MakeGradient()), f = Encode(MakeFlux()), p = Encode(MakePlan());
  for (int i = 0; i < 50; ++i) {
    Publish(bus, prefix + "_GRADIENT", g, i);
    Publish(bus, prefix + "_FLUX", f, i);
    Publish(bus, prefix + "_PLAN", p, i);
    Publish(bus, prefix + "_PLAN_EXTRA", p, i);  // not excluded: the regex is anchored
    Publish(bus, "OTHER_" + prefix, g, i);       // not matched by --channel
  }
  const auto j = StopLogger(run, [&] { return CountEvents(log).events >= 100; });
  const std::map<std::string, int64_t> want = {{prefix + "_GRADIENT", 50},
                                               {prefix + "_PLAN_EXTRA", 50}};
  EXPECT_EQ(ChannelsIn(log), want) << kRouteHint;
  EXPECT_EQ(j["messages"], 100);
  EXPECT_EQ(j["channels"].size(), 2u);
}

TEST(PevLogger, RotatesIntoCompleteLogs) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  const ScratchDir dir("logger_rotate");
  const std::string url = UdpmUrl(7874);
  const std::string channel = Unique("ROT") + "_GRADIENT";
  const fs::path logs = dir / "logs";  // created by pev-logger: the pattern names a directory
  LoggerRun run = StartLogger({"--lcm-url", url, "--channel", channel, "--rotate-mb", "0.05", "--out",
                         (logs / "rot-%Y%m%d-{n}.lcmlog").string()},
                        dir / "summary.json");
  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << kRouteHint;
  constexpr int kN = 400;
  pev::gradient_t m = MakeGradient();
  m.slots = 96;  // about 3 KB, so 0.05 MB holds ~17 messages
  m.num_active = m.num_spread = 96;
  m.z = m.x = m.spread_hi = m.spread_lo = std::vector<double>(96, 1.0);
  m.num_echoes = 0;
  m.echo_owner.clear();
  m.echo_applied.clear();
  for (int i = 0; i < kN; ++i) {
    m.header.seq = i;
    Publish(bus, channel, Encode(m), i);
  }
  const auto j = StopLogger(run, [&] { return fs::exists(logs) && CountEventsIn(logs) >= kN; });
  ASSERT_TRUE(j["files"].is_array());
  EXPECT_GT(j["files"].size(), 10u);
  int64_t total = 0;
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(logs)) {
    const EventCount c = CountEvents(e.path().string());
    EXPECT_FALSE(c.damaged) << e.path();
    EXPECT_GT(c.events, 0) << e.path();
    total += c.events;
    ++files;
  }
  EXPECT_EQ(files, j["files"].size());
  EXPECT_EQ(total, kN) << kRouteHint;
  EXPECT_EQ(j["messages"], kN);
  EXPECT_EQ(j["seq_gaps"], 0);
}

TEST(PevLogger, ExitCodes) {
  ASSERT_TRUE(fs::exists(PevLogger())) << PevLogger();
  const ScratchDir dir("logger_args");
  const std::string out = (dir / "x.lcmlog").string();
  const auto run = [](const std::vector<std::string>& args) {
    std::vector<std::string> argv = {PevLogger()};
    argv.insert(argv.end(), args.begin(), args.end());
    Child c = Spawn(argv);
    return WaitExit(c.pid, 10000);
  };
  EXPECT_EQ(run({"--lcm-url", "memq://"}), 2);  // no --out
  EXPECT_EQ(run({"--lcm-url", "memq://", "--out", out, "--channel", "(["}), 2);
  EXPECT_EQ(run({"--lcm-url", "memq://", "--out", out, "--exclude", "(["}), 2);
  EXPECT_EQ(run({"--lcm-url", "memq://", "--out", out, "--rotate-mb", "1"}), 2);  // no {n}
  EXPECT_EQ(run({"--lcm-url", "memq://", "--out", out, "--rotate-mb", "-1"}), 2);
  EXPECT_EQ(run({"--lcm-url", "nope://", "--out", out}), 1);
  EXPECT_EQ(run({"--lcm-url", "memq://", "--out", "/proc/none/x.lcmlog"}), 1);
  const std::string summary = (dir / "s.json").string();
  EXPECT_EQ(run({"--lcm-url", "memq://", "--out", out, "--duration-s", "0.2", "--summary",
                 summary}),
            0);
  std::ifstream in(summary);
  ASSERT_TRUE(in.good());
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["messages"], 0);
  EXPECT_EQ(j["files"].size(), 1u);
  EXPECT_FALSE(CountEvents(out).damaged);
}

}  // namespace
}  // namespace pevsched::logger_test
