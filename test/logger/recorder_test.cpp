// pev-logger as a real process on udpm, driven with lcm-logger's flags: everything recorded,
// sequence gaps counted exactly, channel filters (-c, -v, LCM_SELF_TEST), split files each
// complete, the default file name, refusing to overwrite, bad arguments.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <map>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "logger_harness.hpp"
#include "protocol/codec.hpp"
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
  LoggerRun run = StartLogger({"-l", url, "-c", prefix + "_.*", log}, dir / "summary.json");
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
  LoggerRun run = StartLogger({"--lcm-url", url, "--channel", channel, log}, dir / "summary.json");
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

TEST(PevLogger, InvertedChannelsAndNoSelfTestByDefault) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  const ScratchDir dir("logger_filter");
  const std::string log = (dir / "f.lcmlog").string(), self = (dir / "self.lcmlog").string();
  const std::string url = UdpmUrl(7873);
  const std::string prefix = Unique("FLT");
  // -v: everything that -c does not match (anchored), as lcm-logger.
  LoggerRun run = StartLogger({"-l", url, "-v", "-c", prefix + "_(FLUX|PLAN)", log}, dir / "summary.json");
  // A second recorder at once, keeping LCM_SELF_TEST: it is on the bus, just left out above.
  LoggerRun with_self = StartLogger({"-l", url, "-c", "LCM_SELF_TEST", "--self-test", self},
                                    dir / "self.json");
  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << kRouteHint;
  // LCM's udpm sends LCM_SELF_TEST when an instance first subscribes (every fleet process does).
  bus.Subscribe(Unique("NOTHING"), [](const ReceivedMessage&) {});
  const Bytes g = Encode(MakeGradient()), f = Encode(MakeFlux()), p = Encode(MakePlan());
  for (int i = 0; i < 50; ++i) {
    Publish(bus, prefix + "_GRADIENT", g, i);
    Publish(bus, prefix + "_FLUX", f, i);
    Publish(bus, prefix + "_PLAN", p, i);
    Publish(bus, prefix + "_PLAN_EXTRA", p, i);  // recorded: the regex is anchored
    Publish(bus, "OTHER_" + prefix, g, i);
  }
  const auto j = StopLogger(run, [&] { return CountEvents(log).events >= 150; });
  const auto js = StopLogger(with_self, [&] { return CountEvents(self).events >= 1; });
  const std::map<std::string, int64_t> want = {{prefix + "_GRADIENT", 50},
                                               {prefix + "_PLAN_EXTRA", 50},
                                               {"OTHER_" + prefix, 50}};
  EXPECT_EQ(ChannelsIn(log), want) << kRouteHint;
  EXPECT_EQ(j["messages"], 150);
  EXPECT_GE(ChannelsIn(self)["LCM_SELF_TEST"], 1);
  EXPECT_EQ(js["channels"].size(), 1u);
}

TEST(PevLogger, RotatesIntoCompleteLogs) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  const ScratchDir dir("logger_rotate");
  const std::string url = UdpmUrl(7874);
  const std::string channel = Unique("ROT") + "_GRADIENT";
  const fs::path logs = dir / "logs";  // created by pev-logger: the pattern names a directory
  // As lcm-logger: --split-mb with -i, each file FILE.NN; -s formats the directory's name.
  LoggerRun run = StartLogger({"-l", url, "-c", channel, "--split-mb", "0.05", "-i", "-s",
                               (logs / "rot-%Y.lcmlog").string()},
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
  // The names lcm-logger gives: FILE.00, FILE.01, ... with FILE through strftime.
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  const std::string year = std::to_string(tm.tm_year + 1900);
  for (size_t i = 0; i < j["files"].size(); ++i)
    EXPECT_EQ(j["files"][i], (logs / fmt::format("rot-{}.lcmlog.{:02d}", year, i)).string());
  EXPECT_EQ(j["messages"], kN);
  EXPECT_EQ(j["seq_gaps"], 0);
}

struct Ran {
  int code;
  std::string out, err;
};

Ran RunLogger(const std::vector<std::string>& args, const std::string& cwd = "") {
  std::vector<std::string> argv = {PevLogger()};
  argv.insert(argv.end(), args.begin(), args.end());
  if (!cwd.empty()) {  // lcm-logger's default name is relative to the working directory
    std::string cmd = "cd '" + cwd + "' && exec";
    for (const auto& a : argv) cmd += " '" + a + "'";
    argv = {"/bin/sh", "-c", cmd};
  }
  Child c = Spawn(argv);
  const int code = WaitExit(c.pid, 10000);
  return {code, ReadAll(c.out_fd), ReadAll(c.err_fd)};
}

std::string Contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(PevLogger, ExitCodes) {
  ASSERT_TRUE(fs::exists(PevLogger())) << PevLogger();
  const ScratchDir dir("logger_args");
  const std::string out = (dir / "x.lcmlog").string();
  const auto run = [](const std::vector<std::string>& args) { return RunLogger(args).code; };
  EXPECT_EQ(run({"-l", "memq://", "-c", "([", "-v", out}), 2);
  EXPECT_EQ(run({"-l", "memq://", "--split-mb", "1", out}), 2);  // no -i
  EXPECT_EQ(run({"-l", "memq://", "--split-mb", "-1", "-i", out}), 2);
  EXPECT_EQ(run({"-l", "memq://", "--disk-quota", "lots", out}), 2);
  EXPECT_EQ(run({"-l", "memq://", "--rotate-mb", "1", out}), 2);  // the old flags are gone
  EXPECT_FALSE(fs::exists(out));  // nothing written by a refused command line
  EXPECT_EQ(run({"-l", "nope://", out}), 1);
  EXPECT_EQ(run({"-l", "memq://", "/proc/none/x.lcmlog"}), 1);
  // More free space asked for than any disk has: refused before anything is created.
  EXPECT_EQ(run({"-l", "memq://", "--disk-quota", "1000000TB", out}), 1);
  EXPECT_FALSE(fs::exists(out));
  const std::string summary = (dir / "s.json").string();
  EXPECT_EQ(run({"-l", "memq://", out, "--duration-s", "0.2", "--summary", summary}), 0);
  std::ifstream in(summary);
  ASSERT_TRUE(in.good());
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["messages"], 0);
  EXPECT_EQ(j["files"].size(), 1u);
  EXPECT_FALSE(CountEvents(out).damaged);
}

TEST(PevLogger, NeverOverwritesWithoutForce) {
  ASSERT_TRUE(fs::exists(PevLogger())) << PevLogger();
  const ScratchDir dir("logger_overwrite");
  const std::string out = (dir / "kept.lcmlog").string();
  {  // a recording worth keeping: two events
    LogWriter w(out);
    const auto b = Encode(MakeGradient());
    ASSERT_TRUE(w.Write("PEV_GRADIENT", 1, b.data(), b.size()));
    ASSERT_TRUE(w.Write("PEV_GRADIENT", 2, b.data(), b.size()));
    ASSERT_TRUE(w.Close());
  }
  const std::string before = Contents(out);
  const Ran refused = RunLogger({"-l", "memq://", "--duration-s", "0.1", out});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("refusing to overwrite"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find(out), std::string::npos) << refused.err;
  EXPECT_EQ(Contents(out), before);
  // -a appends: the two events are still there, still a readable log.
  EXPECT_EQ(RunLogger({"-l", "memq://", "--duration-s", "0.1", "-a", out}).code, 0);
  EXPECT_EQ(Contents(out), before);
  EXPECT_EQ(CountEvents(out).events, 2);
  // -f overwrites.
  EXPECT_EQ(RunLogger({"-l", "memq://", "--duration-s", "0.1", "-f", out}).code, 0);
  EXPECT_EQ(CountEvents(out).events, 0);
  // -i never touches it: FILE.00 is written instead.
  EXPECT_EQ(RunLogger({"-l", "memq://", "--duration-s", "0.1", "-i", out}).code, 0);
  EXPECT_TRUE(fs::exists(out + ".00"));
}

TEST(PevLogger, DefaultFileNameIsLcmLoggers) {
  ASSERT_TRUE(fs::exists(PevLogger())) << PevLogger();
  const ScratchDir dir("logger_default_name");
  const std::string cwd = (dir / ".").string();
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char day[32];
  std::strftime(day, sizeof day, "lcmlog-%Y-%m-%d", &tm);
  const Ran first = RunLogger({"-l", "memq://", "--duration-s", "0.1"}, cwd);
  ASSERT_EQ(first.code, 0) << first.err;
  const Ran second = RunLogger({"-l", "memq://", "--duration-s", "0.1"}, cwd);
  ASSERT_EQ(second.code, 0) << second.err;
  // The first free number each time (a run across midnight would see two days).
  EXPECT_TRUE(fs::exists(dir / (std::string(day) + ".00"))) << first.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / ".")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), 2u);
  EXPECT_EQ(names[1], std::string(day) + ".01");
}

TEST(PevLogger, QuietPrintsNothingButErrors) {
  ASSERT_TRUE(fs::exists(PevLogger())) << PevLogger();
  const ScratchDir dir("logger_quiet");
  const Ran loud = RunLogger({"-l", "memq://", "--duration-s", "0.1", (dir / "a").string()});
  EXPECT_NE(loud.out.find("pev-logger: 0 messages"), std::string::npos) << loud.out;
  EXPECT_NE(loud.err.find("recording"), std::string::npos) << loud.err;
  const Ran quiet = RunLogger({"-q", "-l", "memq://", "--duration-s", "0.1", (dir / "b").string()});
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.out, "");
  EXPECT_EQ(quiet.err, "");
  EXPECT_TRUE(fs::exists(dir / "b"));
}

}  // namespace
}  // namespace pevsched::logger_test
