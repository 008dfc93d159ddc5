// pev-logger and the stock LCM tools as real processes on udpm: pev-logger's log read back by
// LogBus, and a log replayed by /usr/bin/lcm-logplayer to a subscriber. (pev-logger's own
// behaviour is tested in test/logger.)
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "messages.hpp"
#include "support/paths.hpp"
#include "support/process.hpp"
#include "support/scratch.hpp"
#include "protocol/codec.hpp"
#include "transport/event_log.hpp"
#include "transport/lcm_bus.hpp"
#include "transport/log_bus.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;
using Bytes = std::vector<uint8_t>;

int64_t CountEvents(const std::string& path) {
  LogReader r(path);
  LogRecord rec;
  int64_t n = 0;
  while (r.Next(&rec)) ++n;
  return n;
}

std::string PevLogger() { return Tool("pev-logger"); }

TEST(PevLoggerLog, RecordsWhatIsPublishedAndLogBusReadsItBack) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  ASSERT_FALSE(BinDir().empty()) << "PEV_BIN_DIR is not set";
  ASSERT_TRUE(std::filesystem::exists(PevLogger())) << PevLogger();
  const auto dir = ScratchDir("pev_record");
  const std::string log = (dir / "rec.lcmlog").string();
  const std::string url = UdpmUrl(7742);
  const std::string prefix = Unique("REC");
  Child rec = Spawn({PevLogger(), "-l", url, "-c", prefix + "_.*", log});
  ASSERT_GT(rec.pid, 0);
  std::string err;
  ASSERT_TRUE(WaitForLine(rec.err_fd, "recording", 10000, &err)) << "pev-logger said: " << err;

  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << kRouteHint;
  std::vector<std::pair<std::string, Bytes>> sent;
  for (int i = 0; i < 300; ++i) {
    const std::string channel = prefix + (i % 3 == 0 ? "_GRADIENT" : i % 3 == 1 ? "_FLUX" : "_PLAN");
    const Bytes data = i % 3 == 0   ? Encode(MakeGradient(1, i, i))
                       : i % 3 == 1 ? Encode(MakeFlux())
                                    : Encode(MakePlan());
    ASSERT_TRUE(bus.Publish(channel, data.data(), data.size())) << kRouteHint;
    sent.emplace_back(channel, data);
    if (i % 50 == 49) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const Bytes other = Encode(MakeFlux());
  ASSERT_TRUE(bus.Publish(Unique("NOT_RECORDED"), other.data(), other.size()));
  // The writer flushes every batch: wait until all of it is on disk, then stop it as a user would.
  for (int i = 0; i < 200 && CountEvents(log) < 300; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(::kill(rec.pid, SIGINT), 0);
  const int code = WaitExit(rec.pid, 10000);
  const std::string summary = pevsched::testing::ReadAll(rec.out_fd);
  EXPECT_EQ(code, 0) << pevsched::testing::ReadAll(rec.err_fd);
  EXPECT_NE(summary.find("300 messages"), std::string::npos) << summary;
  EXPECT_NE(summary.find(prefix + "_FLUX 100"), std::string::npos) << summary;

  LogBus replay(log, LogBus::Mode::kRead);
  ASSERT_TRUE(replay.good()) << replay.error();
  std::vector<std::pair<std::string, Bytes>> got;
  replay.Subscribe(".*", [&](const ReceivedMessage& m) {
    const auto* p = static_cast<const uint8_t*>(m.data);
    got.emplace_back(m.channel, Bytes(p, p + m.size));
  });
  while (replay.Handle(0) > 0) {
  }
  EXPECT_FALSE(replay.damaged()) << replay.error();
  ASSERT_EQ(got.size(), sent.size()) << "a lost packet on loopback multicast? " << kRouteHint;
  EXPECT_TRUE(got == sent);
}

TEST(LcmLogplayer, ReplaysOurLogToASubscriberIntact) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  const std::string player = "/usr/bin/lcm-logplayer";
  ASSERT_TRUE(std::filesystem::exists(player)) << "install liblcm-bin";
  const auto dir = ScratchDir("logplayer");
  const std::string log = (dir / "play.lcmlog").string();
  const std::string channel = Unique("LP_GRADIENT");
  constexpr int kMessages = 100;
  std::vector<Bytes> sent;
  {
    LogWriter w(log);
    ASSERT_TRUE(w.good()) << w.error();
    const int64_t t0 = 1'700'000'000'000'000;
    for (int i = 0; i < kMessages; ++i) {
      sent.push_back(Encode(MakeGradient(2, i, i)));
      ASSERT_TRUE(w.Write(channel, t0 + 1000 * i, sent.back().data(), sent.back().size()));
    }
    ASSERT_TRUE(w.Close());
  }
  const std::string url = UdpmUrl(7743);
  LcmBus bus(url);
  ASSERT_TRUE(bus.good()) << kRouteHint;
  std::vector<Bytes> got;
  bus.Subscribe(channel, [&](const ReceivedMessage& m) {
    const auto* p = static_cast<const uint8_t*>(m.data);
    got.emplace_back(p, p + m.size);
  });
  Child play = Spawn({player, "--lcm-url=" + url, log});
  ASSERT_GT(play.pid, 0);
  for (int i = 0; i < 200 && static_cast<int>(got.size()) < kMessages; ++i) bus.Handle(50);
  EXPECT_EQ(WaitExit(play.pid, 10000), 0) << pevsched::testing::ReadAll(play.err_fd);
  while (bus.Handle(0) > 0) {
  }
  ASSERT_EQ(static_cast<int>(got.size()), kMessages) << kRouteHint;
  EXPECT_TRUE(got == sent);
  pev::gradient_t g;
  ASSERT_TRUE(Decode(got.back().data(), got.back().size(), &g));
  EXPECT_EQ(g.header.seq, kMessages - 1);
}

}  // namespace
}  // namespace pevsched
