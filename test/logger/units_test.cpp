// pev-logger's pieces in process: path patterns, header peeking, sequence gaps, rotation.
#include <gtest/gtest.h>

#include <filesystem>

#include <fmt/format.h>

#include "logger/log_naming.hpp"
#include "logger/rotating_log.hpp"
#include "logger/run_stats.hpp"
#include "transport/event_log.hpp"
#include "transport/messages.hpp"
#include "support/paths.hpp"
#include "support/process.hpp"
#include "support/scratch.hpp"

namespace pevsched::logger {
namespace {

using namespace pevsched::testing;

TEST(Strftime, FormatsLocalTime) {
  std::tm tm{};
  tm.tm_year = 126;
  tm.tm_mon = 11;
  tm.tm_mday = 13;
  tm.tm_hour = 23;
  tm.tm_min = 5;
  tm.tm_sec = 9;
  tm.tm_isdst = -1;
  const std::time_t t = std::mktime(&tm);
  EXPECT_EQ(Strftime("logs/pev-%Y%m%d-%H%M%S.lcmlog", t), "logs/pev-20261213-230509.lcmlog");
  EXPECT_EQ(Strftime("plain.lcmlog", t), "plain.lcmlog");
  EXPECT_EQ(Strftime("", t), "");
}

TEST(PeekHeader, ReadsTheHeaderOfEveryTypeAndNothingElse) {
  const auto g = Encode(MakeGradient(4, 9, 17));
  const auto h = PeekHeader(g.data(), g.size());
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->sender_id, 4);
  EXPECT_EQ(h->iteration, 9);
  EXPECT_EQ(h->seq, 17);
  EXPECT_EQ(h->fleet_id, kFleet);
  EXPECT_EQ(h->horizon_id, kHorizon);
  for (const auto& bytes : {Encode(MakeHorizon()), Encode(MakeAgentProblem()), Encode(MakeFlux()),
                            Encode(MakePlan())})
    EXPECT_TRUE(PeekHeader(bytes.data(), bytes.size()).has_value());
  const std::vector<uint8_t> junk(64, 0xab);
  EXPECT_FALSE(PeekHeader(junk.data(), junk.size()).has_value());
  EXPECT_FALSE(PeekHeader(g.data(), 20).has_value());
}

TEST(RunStats, CountsGapsPerChannelAndSender) {
  RunStats s;
  for (int64_t seq : {0, 1, 3, 4, 7}) {  // 2, 5, 6 missing
    const auto b = Encode(MakeGradient(1, 0, seq));
    s.Add("G", b.data(), b.size());
  }
  for (int64_t seq : {0, 1, 2}) {  // another sender, complete
    const auto b = Encode(MakeGradient(2, 0, seq));
    s.Add("G", b.data(), b.size());
  }
  const auto dup = Encode(MakeGradient(2, 0, 1));
  s.Add("G", dup.data(), dup.size());
  const std::vector<uint8_t> other(10, 1);
  s.Add("RAW", other.data(), other.size());
  EXPECT_EQ(s.messages(), 10);
  EXPECT_EQ(s.seq_gaps(), 3);
  EXPECT_EQ(s.duplicates(), 1);
  const auto j = s.ToJson();
  EXPECT_EQ(j["channels"]["G"]["seq_gaps"], 3);
  EXPECT_EQ(j["channels"]["RAW"]["tracked"], 0);
  EXPECT_EQ(j["channels"]["RAW"]["bytes"], 10);
}

TEST(RotatingLog, EveryFileIsACompleteLog) {
  const ScratchDir dir("rotating_log");
  NamingOptions naming;
  naming.file = (dir / "r.lcmlog").string();
  naming.increment = true;
  RotatingLog log(LogNamer(naming), 10000);
  ASSERT_TRUE(log.Open()) << log.error();
  const auto b = Encode(MakeGradient());
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(log.Write("G", i, b.data(), b.size())) << log.error();
  ASSERT_TRUE(log.Close());
  ASSERT_GT(log.files().size(), 1u);
  int64_t total = 0;
  for (const auto& f : log.files()) {
    LogReader r(f);
    LogRecord rec;
    while (r.Next(&rec)) ++total;
    EXPECT_FALSE(r.damaged()) << f << ": " << r.error();
    EXPECT_LE(std::filesystem::file_size(f), 10000 + b.size() + 64) << f;
  }
  EXPECT_EQ(total, 100);
  // lcm-logger's split names: FILE.00, FILE.01, ... in order.
  for (size_t i = 0; i < log.files().size(); ++i)
    EXPECT_EQ(log.files()[i], (dir / fmt::format("r.lcmlog.{:02d}", i)).string());
}

}  // namespace
}  // namespace pevsched::logger
