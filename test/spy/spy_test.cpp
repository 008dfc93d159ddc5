// pev-spy end to end: logs written with LogWriter at known timestamps, the real binary run on
// them, its table, --decode lines, damage handling and exit codes checked.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pev/gradient_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"
#include "protocol/codec.hpp"
#include "support/paths.hpp"
#include "support/process.hpp"
#include "support/run.hpp"
#include "support/scratch.hpp"
#include "transport/event_log.hpp"
#include "transport/lcm_bus.hpp"
#include "protocol/signal_record.hpp"

namespace pevsched {
namespace {

namespace fs = std::filesystem;

// pev-spy with `args`: its exit code, stdout and stderr apart.
testing::SplitRun Spy(const std::string& args) {
  static const fs::path scratch = testing::Scratch("spy_stderr");
  return testing::ShellSplit(testing::Tool("pev-spy") + " " + args, scratch);
}

pev::gradient_t Gradient(int station, int iteration, int64_t horizon) {
  pev::gradient_t g{};
  g.header.fleet_id = 7;
  g.header.horizon_id = horizon;
  g.header.sender_id = station;
  g.header.iteration = iteration;
  g.header.seq = iteration;
  g.slots = 3;
  g.num_active = 3;
  g.num_spread = 3;
  g.z = {0.1, 0.2, 0.3};
  g.x = {1, 2, 3};
  g.f = 4.5;
  g.spread_hi = g.z;
  g.spread_lo = g.z;
  g.criterion = "none";
  return g;
}

pev::horizon_t Horizon(int64_t horizon) {
  pev::horizon_t h{};
  h.header.horizon_id = horizon;
  h.header.sender_id = 3;
  h.slots = 2;
  h.available_kw = {10, 20};
  h.stations = 2;
  h.present = {1, 0};
  SetSignalRecord({}, &h);
  return h;
}

pev::plan_t Plan() {
  pev::plan_t p{};
  p.slots = 1;
  p.stations = 2;
  p.x = {{1.0}, {2.0}};
  p.s = {0.5};
  p.reason = "ok";
  return p;
}

// Timestamps and messages the tests know the table of.
constexpr int64_t kT0 = 1'700'000'000'000'000;
constexpr int kGradients = 20;       // on GRADIENT, every 10 ms from kT0
constexpr int kHorizons = 5;         // on HORIZON, at kT0 + 100 ms * i, i^2 ms late
constexpr int kGarbledGradients = 3;  // also on GRADIENT: right fingerprint, cut short

class SpyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::Scratch(std::string("spy_test_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  // GRADIENT (gradient_t, 20 good + 3 short), HORIZON (horizon_t), PLAN (plan_t, one message),
  // MYSTERY (an unknown fingerprint). Returns the path.
  std::string WriteLog(const std::string& name) {
    const std::string path = (dir_ / name).string();
    LogWriter w(path);
    EXPECT_TRUE(w.good()) << w.error();
    for (int i = 0; i < kGradients; ++i) {
      const auto buf = Encode(Gradient(i % 2, i / 2, i < 10 ? 100 : 101));
      EXPECT_TRUE(w.Write("GRADIENT", kT0 + i * 10'000, buf.data(), buf.size()));
      if (i < kHorizons) {
        const auto hb = Encode(Horizon(100 + i));
        EXPECT_TRUE(w.Write("HORIZON", kT0 + i * 100'000 + i * i * 1000, hb.data(), hb.size()));
      }
    }
    for (int i = 0; i < kGarbledGradients; ++i) {
      auto buf = Encode(Gradient(0, 99, 100));
      buf.resize(buf.size() - 5);
      EXPECT_TRUE(w.Write("GRADIENT", kT0 + 200'000 + i * 10'000, buf.data(), buf.size()));
    }
    const auto pb = Encode(Plan());
    EXPECT_TRUE(w.Write("PLAN", kT0 + 5000, pb.data(), pb.size()));
    const std::vector<uint8_t> mystery = {0xde, 0xad, 0xbe, 0xef, 0, 1, 2, 3, 9, 9};
    for (int i = 0; i < 4; ++i)
      EXPECT_TRUE(w.Write("MYSTERY", kT0 + i * 250'000, mystery.data(), mystery.size()));
    EXPECT_TRUE(w.Close());
    return path;
  }

  static nlohmann::json Row(const nlohmann::json& rows, const std::string& channel) {
    for (const auto& r : rows)
      if (r["channel"] == channel) return r;
    return nullptr;
  }

  fs::path dir_;
};

TEST_F(SpyTest, TableCountsRatesTypesAndUndecodable) {
  const std::string log = WriteLog("known.lcmlog");
  const testing::SplitRun r = Spy(log + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = nlohmann::json::parse(r.out);
  ASSERT_EQ(rows.size(), 4u);

  const auto g = Row(rows, "GRADIENT");
  EXPECT_EQ(g["type"], "gradient_t");
  EXPECT_EQ(g["msgs"], kGradients + kGarbledGradients);
  EXPECT_EQ(g["undecodable"], kGarbledGradients);
  // 23 messages, evenly 10 ms apart (the garbled ones continue the train at 200..220 ms).
  const double g_span_s = 0.220;
  EXPECT_NEAR(g["hz"].get<double>(), 22 / g_span_s, 1e-6);
  EXPECT_NEAR(g["period_ms"].get<double>(), 1000 * g_span_s / 22, 1e-6);
  EXPECT_NEAR(g["jitter_ms"].get<double>(), 0.0, 1e-6);

  // Horizons at 0, 101, 204, 309, 416 ms: intervals 101, 103, 105, 107 ms.
  const auto h = Row(rows, "HORIZON");
  EXPECT_EQ(h["type"], "horizon_t");
  EXPECT_EQ(h["msgs"], kHorizons);
  EXPECT_EQ(h["undecodable"], 0);
  EXPECT_NEAR(h["hz"].get<double>(), 4 / 0.416, 1e-6);
  EXPECT_NEAR(h["jitter_ms"].get<double>(), std::sqrt(5.0), 1e-6);  // population std dev
  const double h_bytes = kHorizons * static_cast<double>(Encode(Horizon(0)).size());
  EXPECT_NEAR(h["bandwidth_kbs"].get<double>(), h_bytes / 1024 / 0.416, 1e-6);

  const auto p = Row(rows, "PLAN");
  EXPECT_EQ(p["type"], "plan_t");
  EXPECT_EQ(p["msgs"], 1);
  EXPECT_EQ(p["hz"], 0.0);  // one message has no rate

  const auto m = Row(rows, "MYSTERY");
  EXPECT_EQ(m["type"], "?? deadbeef00010203");
  EXPECT_EQ(m["msgs"], 4);
  EXPECT_EQ(m["undecodable"], 4);  // as lcm-spy counts a type it has no class for
  EXPECT_NEAR(m["hz"].get<double>(), 4.0, 1e-9);
}

TEST_F(SpyTest, TextTableHasHeaderAndOneRowPerChannel) {
  const testing::SplitRun r = Spy(WriteLog("text.lcmlog"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(r.out);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 5u) << r.out;
  for (const char* col : {"Channel", "Type", "Msgs", "Hz", "1/Hz (ms)", "Jitter (ms)",
                          "Bandwidth (KB/s)", "Undecodable"})
    EXPECT_NE(lines[0].find(col), std::string::npos) << col;
  EXPECT_NE(r.out.find("?? deadbeef00010203"), std::string::npos);
}

std::vector<nlohmann::json> JsonLines(const std::string& out) {
  std::vector<nlohmann::json> v;
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);) v.push_back(nlohmann::json::parse(l));
  return v;
}

TEST_F(SpyTest, DecodePrintsEveryFieldAsJsonLines) {
  const std::string log = WriteLog("decode.lcmlog");
  const testing::SplitRun r = Spy(log + " --decode GRADIENT");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = JsonLines(r.out);
  ASSERT_EQ(lines.size(), static_cast<size_t>(kGradients));  // the short ones are skipped
  EXPECT_NE(r.err.find("3 undecodable"), std::string::npos) << r.err;
  const auto& first = lines[0];
  EXPECT_EQ(first["type"], "gradient_t");
  EXPECT_EQ(first["timestamp_us"], kT0);
  for (const char* f : {"header", "slots", "num_active", "z", "x", "f", "num_spread", "spread_hi", "spread_lo", "finished",
                        "criterion", "num_echoes", "echo_owner", "echo_applied"})
    EXPECT_TRUE(first["msg"].contains(f)) << f;
  for (const char* f : {"fleet_id", "horizon_id", "sender_id", "iteration", "seq"})
    EXPECT_TRUE(first["msg"]["header"].contains(f)) << f;
  EXPECT_EQ(first["msg"]["header"]["fleet_id"], 7);
  EXPECT_EQ(first["msg"]["x"], nlohmann::json({1.0, 2.0, 3.0}));
  EXPECT_EQ(first["msg"]["criterion"], "none");

  const auto plan = JsonLines(Spy(log + " --decode PLAN").out);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0]["msg"]["x"], nlohmann::json({{1.0}, {2.0}}));
}

TEST_F(SpyTest, DecodeFiltersSelect) {
  const std::string log = WriteLog("filters.lcmlog");
  auto count = [&](const std::string& args) {
    const testing::SplitRun r = Spy(log + " --decode GRADIENT " + args);
    EXPECT_EQ(r.code, 0) << args << ": " << r.err;
    return JsonLines(r.out);
  };
  EXPECT_EQ(count("--horizon 101").size(), 10u);
  const auto st1 = count("--station 1");
  EXPECT_EQ(st1.size(), 10u);
  for (const auto& l : st1) EXPECT_EQ(l["msg"]["header"]["sender_id"], 1);
  // Iterations are i / 2: 2..4 is i = 4..9.
  EXPECT_EQ(count("--iteration-min 2 --iteration-max 4").size(), 6u);
  // Seconds after the log's first event: i * 10 ms in [0.045, 0.105] is i = 5..10.
  EXPECT_EQ(count("--time-min-s 0.045 --time-max-s 0.105").size(), 6u);
  EXPECT_EQ(count("--limit 3").size(), 3u);
  EXPECT_EQ(count("--station 0 --horizon 100 --limit 2").size(), 2u);
}

TEST_F(SpyTest, BadArgumentsAndMissingFileExit2) {
  EXPECT_EQ(Spy("").code, 2);
  EXPECT_EQ(Spy("--no-such-flag x").code, 2);
  EXPECT_EQ(Spy((dir_ / "missing.lcmlog").string()).code, 2);
  EXPECT_EQ(Spy(WriteLog("a.lcmlog") + " --follow").code, 2);
  EXPECT_EQ(Spy(WriteLog("b.lcmlog") + " --decode GRADIENT --lcm-spy-columns").code, 2);
  EXPECT_EQ(Spy("--help").code, 0);
}

// A --decode of a channel the log does not have would print nothing and look like success.
TEST_F(SpyTest, DecodeOfAChannelNotInTheLogIsRefused) {
  const testing::SplitRun r = Spy(WriteLog("nope.lcmlog") + " --decode NOPE");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("--decode \"NOPE\""), std::string::npos) << r.err;
  for (const char* channel : {"GRADIENT", "HORIZON", "PLAN", "MYSTERY"})  // the ones WriteLog wrote
    EXPECT_NE(r.err.find(channel), std::string::npos) << channel << ": " << r.err;
}

// The filters act on --decode's lines: without --decode each would be ignored, silently.
TEST_F(SpyTest, DecodeFiltersWithoutDecodeAreRefused) {
  const std::string log = WriteLog("filters_alone.lcmlog");
  for (const std::string filter : {"--horizon 100", "--station 1", "--iteration-min 2", "--iteration-max 4",
                                   "--time-min-s 0.1", "--time-max-s 0.2", "--limit 3"}) {
    const testing::SplitRun r = Spy(log + " --json " + filter);
    EXPECT_EQ(r.code, 2) << filter;
    EXPECT_TRUE(r.out.empty()) << filter << ": " << r.out;
    const std::string name = filter.substr(0, filter.find(' '));
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--decode"), std::string::npos) << r.err;
  }
}

TEST_F(SpyTest, TruncatedLogIsReadUpToTheDamage) {
  const std::string log = WriteLog("trunc.lcmlog");
  // Cut inside the 16th event (past its magic number): the 15 before it are intact.
  constexpr int kIntact = 15;
  int64_t cut = 0;
  {
    LogReader r(log);
    LogRecord rec;
    for (int i = 0; i <= kIntact && r.Next(&rec); ++i) cut = rec.offset + 10;
  }
  fs::resize_file(log, static_cast<uintmax_t>(cut));
  const testing::SplitRun r = Spy(log + " --json");
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("damage at offset"), std::string::npos) << r.err;
  int64_t total = 0;
  for (const auto& row : nlohmann::json::parse(r.out)) total += row["msgs"].get<int64_t>();
  EXPECT_EQ(total, kIntact);
}

TEST_F(SpyTest, InsertedGarbageIsReportedAndSkippedWithResync) {
  const std::string clean = WriteLog("clean.lcmlog");
  std::ifstream in(clean, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // Insert garbage just before the 10th event (found by the reader's offsets).
  LogReader reader(clean);
  LogRecord rec;
  int64_t at = 0;
  for (int i = 0; i < 10 && reader.Next(&rec); ++i) at = rec.offset;
  const std::string garbage(137, '\x5a');
  bytes.insert(static_cast<size_t>(at), garbage);
  const std::string bad = (dir_ / "garbage.lcmlog").string();
  std::ofstream(bad, std::ios::binary) << bytes;

  const testing::SplitRun stop = Spy(bad + " --json");
  ASSERT_EQ(stop.code, 3) << stop.err;
  int64_t stop_total = 0;
  for (const auto& row : nlohmann::json::parse(stop.out)) stop_total += row["msgs"].get<int64_t>();
  // Event 8 ends where the garbage starts, so it is suspect too (not followed by an event).
  EXPECT_EQ(stop_total, 8);

  const testing::SplitRun go = Spy(bad + " --json --resync");
  ASSERT_EQ(go.code, 3) << go.err;
  EXPECT_NE(go.err.find("bytes skipped, resumed at"), std::string::npos) << go.err;
  int64_t go_total = 0;
  for (const auto& row : nlohmann::json::parse(go.out)) go_total += row["msgs"].get<int64_t>();
  // Only event 8 is lost: the reader resyncs at the first well-framed event after the garbage.
  EXPECT_EQ(go_total, kGradients + kHorizons + kGarbledGradients + 1 + 4 - 1);
  EXPECT_EQ(Row(nlohmann::json::parse(go.out), "MYSTERY")["msgs"], 4);
}

TEST_F(SpyTest, InvalidUtf8ChannelAndStringStillPrintJson) {
  const std::string path = (dir_ / "utf8.lcmlog").string();
  {
    LogWriter w(path);
    auto g = Gradient(0, 0, 100);
    g.criterion = "bad\xf5\xff";
    const auto buf = Encode(g);
    ASSERT_TRUE(w.Write("CH\xf5\xff", kT0, buf.data(), buf.size()));
    ASSERT_TRUE(w.Close());
  }
  const testing::SplitRun table = Spy(path + " --json");
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_EQ(nlohmann::json::parse(table.out).size(), 1u);
  const testing::SplitRun lines = Spy("'" + path + "' --decode \"$(printf 'CH\\365\\377')\"");  // sh: no $'...'
  ASSERT_EQ(lines.code, 0) << lines.err;
  ASSERT_EQ(JsonLines(lines.out).size(), 1u);
}

// --follow on the real udpm bus (a port of its own): messages published while it listens show
// up in the final table.
TEST_F(SpyTest, FollowCountsLiveMessages) {
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(7950 + getpid() % 40) + "?ttl=0";
  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << "cannot open " << url << ": udpm needs a multicast route; as root run: ip route add 224.0.0.0/4 dev lo";
  const testing::Child spy = testing::Spawn({testing::Tool("pev-spy"), "--follow", "--json", "--duration-s", "2", "--lcm-url", url});
  ASSERT_GT(spy.pid, 0);
  usleep(700'000);  // let it subscribe
  const auto buf = Encode(Gradient(0, 0, 100));
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(bus.Publish("LIVE_GRADIENT", buf.data(), buf.size()));
    usleep(20'000);
  }
  const std::string out = testing::ReadAll(spy.out_fd);
  ASSERT_EQ(testing::WaitExit(spy.pid, 20000), 0) << out << testing::ReadAll(spy.err_fd);
  const auto row = Row(nlohmann::json::parse(out), "LIVE_GRADIENT");
  ASSERT_FALSE(row.is_null()) << out;
  EXPECT_EQ(row["type"], "gradient_t");
  EXPECT_EQ(row["msgs"], 10);
  EXPECT_EQ(row["undecodable"], 0);
}

TEST_F(SpyTest, RandomGarbageNeverCrashes) {
  std::mt19937_64 rng(42);
  const std::string clean = WriteLog("base.lcmlog");
  std::ifstream in(clean, std::ios::binary);
  const std::string base((std::istreambuf_iterator<char>(in)), {});
  for (int trial = 0; trial < 12; ++trial) {
    std::string bytes;
    if (trial < 4) {  // pure noise
      bytes.resize(1 + rng() % 5000);
      for (char& c : bytes) c = static_cast<char>(rng());
    } else {  // the real log with random bytes overwritten
      bytes = base;
      for (int k = 0; k < 1 + trial; ++k) bytes[rng() % bytes.size()] = static_cast<char>(rng());
    }
    const std::string path = (dir_ / ("noise" + std::to_string(trial))).string();
    std::ofstream(path, std::ios::binary) << bytes;
    for (const std::string args : {"", " --resync", " --decode GRADIENT --resync"}) {
      const testing::SplitRun r = Spy(path + args);
      // Noise may hold no GRADIENT event at all: --decode then refuses the channel (exit 2).
      const bool no_channel = args.find("--decode") != std::string::npos && r.code == 2 &&
                              r.err.find("no event of") != std::string::npos;
      EXPECT_TRUE(r.code == 0 || r.code == 3 || no_channel) << "trial " << trial << args << ": " << r.code << r.err;
    }
  }
}

}  // namespace
}  // namespace pevsched
