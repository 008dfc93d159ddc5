// LcmBus: handler exceptions, bad input, and a real udpm round trip between two processes.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "messages.hpp"
#include "support/process.hpp"
#include "protocol/codec.hpp"
#include "transport/lcm_bus.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;

TEST(LcmBus, MemqHandleTimesOutWithZero) {
  LcmBus bus("memq://");
  ASSERT_TRUE(bus.good());
  bus.Subscribe(".*", [](const ReceivedMessage&) {});
  EXPECT_EQ(bus.Handle(0), 0);
  EXPECT_EQ(bus.Handle(20), 0);
  EXPECT_GE(bus.fileno(), 0);
}

TEST(LcmBus, ThrowingHandlerIsRethrownFromHandleAndTheBusKeepsWorking) {
  LcmBus bus("memq://");
  int seen = 0;
  bus.Subscribe("BOOM", [](const ReceivedMessage&) { throw std::runtime_error("handler boom"); });
  bus.Subscribe(".*", [&](const ReceivedMessage&) { ++seen; });
  const char byte = 1;
  for (int round = 0; round < 3; ++round) {
    ASSERT_TRUE(bus.Publish("BOOM", &byte, 1));
    ASSERT_TRUE(bus.Publish("OK", &byte, 1));
    try {
      bus.Handle(100);
      ADD_FAILURE() << "Handle() did not rethrow";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "handler boom");
    }
    EXPECT_EQ(seen, 2 * round + 1);  // the other handler still saw BOOM
    EXPECT_EQ(bus.Handle(100), 1);   // OK was left queued, and arrives now
    EXPECT_EQ(seen, 2 * round + 2);
  }
  EXPECT_EQ(bus.Handle(0), 0);
}

TEST(LcmBus, BadRegexAndBadUrlAreReportedNotFatal) {
  LcmBus bus("memq://");
  EXPECT_THROW(bus.Subscribe("([", [](const ReceivedMessage&) {}), std::invalid_argument);
  int seen = 0;
  bus.Subscribe("A.*", [&](const ReceivedMessage&) { ++seen; });
  const char byte = 0;
  ASSERT_TRUE(bus.Publish("ABC", &byte, 1));
  ASSERT_TRUE(bus.Publish("XABC", &byte, 1));  // anchored: does not match A.*
  bus.Handle(100);
  EXPECT_EQ(seen, 1);

  LcmBus bogus("nosuchprovider://x");
  EXPECT_FALSE(bogus.good());
  EXPECT_FALSE(bogus.Publish("A", &byte, 1));
  EXPECT_EQ(bogus.Handle(0), -1);
  EXPECT_EQ(bogus.fileno(), -1);
  EXPECT_THROW(bogus.Subscribe(".*", [](const ReceivedMessage&) {}), std::invalid_argument);
}

// memq applies no queue capacity; the udpm test below is the one that exercises it.
TEST(LcmBus, MemqDeliversEveryQueuedMessage) {
  LcmBus bus("memq://");
  int seen = 0;
  bus.Subscribe("Q", [&](const ReceivedMessage&) { ++seen; });
  const char byte = 0;
  for (int i = 0; i < 2000; ++i) ASSERT_TRUE(bus.Publish("Q", &byte, 1));
  EXPECT_EQ(bus.Handle(100), 2000);
  EXPECT_EQ(seen, 2000);
}

// A child process publishes N gradients over udpm on loopback; this process receives them.
// The parent does not call Handle() until the child is done, so every message must wait in
// LCM's subscription queue (1.3.1 would keep only 30 of them by default).
TEST(LcmBus, UdpmRoundTripBetweenTwoProcesses) {
  ASSERT_TRUE(HasMulticastRoute()) << kRouteHint;
  const std::string url = UdpmUrl(7741);
  const std::string channel = Unique("UDPM_GRADIENT");
  constexpr int kMessages = 1000;
  int go[2];
  ASSERT_EQ(::pipe(go), 0);
  // Fork before this process creates any LCM thread; the child waits until we subscribed.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(go[1]);
    char c;
    if (::read(go[0], &c, 1) != 1) ::_exit(3);
    LcmBus bus(url);
    if (!bus.good()) ::_exit(4);
    for (int i = 0; i < kMessages; ++i) {
      if (!PublishMessage(bus, channel, MakeGradient(1, 9, i))) ::_exit(5);
      if (i % 25 == 24) ::usleep(1000);  // bursts well inside a default socket buffer
    }
    ::_exit(0);
  }
  ::close(go[0]);
  LcmBus bus(url);
  std::vector<int64_t> seqs;
  bool all_intact = true;
  if (bus.good()) {
    bus.Subscribe(channel, [&](const ReceivedMessage& m) {
      pev::gradient_t g{};
      all_intact = all_intact && Decode(m, &g) &&
                   Encode(g) == Encode(MakeGradient(1, 9, g.header.seq));
      seqs.push_back(g.header.seq);
    });
  }
  ASSERT_EQ(::write(go[1], "g", 1), 1);
  ::close(go[1]);
  const int child_exit = WaitExit(child, 30000);
  ASSERT_TRUE(bus.good()) << "cannot create LCM on " << url << ": " << kRouteHint;
  ASSERT_EQ(child_exit, 0) << "publisher failed (4: LCM init, 5: publish): " << kRouteHint;
  for (int waited = 0; static_cast<int>(seqs.size()) < kMessages && waited < 100; ++waited)
    bus.Handle(100);
  ASSERT_EQ(static_cast<int>(seqs.size()), kMessages)
      << "messages lost on loopback multicast; " << kRouteHint;
  for (int i = 0; i < kMessages; ++i) EXPECT_EQ(seqs[static_cast<size_t>(i)], i);
  EXPECT_TRUE(all_intact);
}

}  // namespace
}  // namespace pevsched
