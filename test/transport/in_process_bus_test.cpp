// InProcessBus / InProcessHub: delivery to other endpoints only, anchored regexes, handlers on
// the receiving thread, the seeded drop model, crashes and injected bytes.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "transport/in_process_bus.hpp"

namespace pevsched {
namespace {

TEST(InProcessBus, DeliversToEveryOtherMatchingEndpointAnchoredAndInOrder) {
  InProcessHub hub;
  auto a = hub.Connect(), b = hub.Connect(), c = hub.Connect();
  std::vector<std::string> at_a, at_b, at_c;
  auto record = [](std::vector<std::string>* v) {
    return [v](const ReceivedMessage& m) {
      v->push_back(m.channel + ":" + std::string(static_cast<const char*>(m.data), m.size));
    };
  };
  a->Subscribe(".*", record(&at_a));
  b->Subscribe("PEV_.*", record(&at_b));
  c->Subscribe("GRAD", record(&at_c));  // anchored: not XGRAD, not GRADIENT
  ASSERT_TRUE(a->Publish("PEV_X", "1", 1));
  ASSERT_TRUE(b->Publish("GRAD", "2", 1));
  ASSERT_TRUE(b->Publish("XGRAD", "3", 1));
  ASSERT_TRUE(a->Publish("GRADIENT", "4", 1));
  ASSERT_TRUE(c->Publish("PEV_Y", "5", 1));
  EXPECT_EQ(a->Handle(0), 3);
  EXPECT_EQ(b->Handle(0), 2);
  EXPECT_EQ(c->Handle(0), 1);
  EXPECT_EQ(at_a, (std::vector<std::string>{"GRAD:2", "XGRAD:3", "PEV_Y:5"}));  // never its own
  EXPECT_EQ(at_b, (std::vector<std::string>{"PEV_X:1", "PEV_Y:5"}));
  EXPECT_EQ(at_c, (std::vector<std::string>{"GRAD:2"}));
  EXPECT_EQ(a->Handle(0), 0);
}

TEST(InProcessBus, OnlyWhatIsPublishedAfterSubscribingArrives) {
  InProcessHub hub;
  auto a = hub.Connect(), b = hub.Connect();
  a->Publish("EARLY", "x", 1);
  int seen = 0;
  b->Subscribe(".*", [&](const ReceivedMessage&) { ++seen; });
  a->Publish("LATE", "y", 1);
  EXPECT_EQ(b->Handle(0), 1);
  EXPECT_EQ(seen, 1);
  EXPECT_EQ(b->subscriptions(), 1);
}

TEST(InProcessBus, HandleWaitsForAnotherThreadsMessageAndDispatchesOnItsOwnThread) {
  InProcessHub hub;
  auto rx = hub.Connect(), tx = hub.Connect();
  std::thread::id handled_on;
  rx->Subscribe("PING", [&](const ReceivedMessage&) { handled_on = std::this_thread::get_id(); });
  std::thread sender([&] { tx->Publish("PING", "p", 1); });
  const int got = rx->Handle(-1);  // blocks until the ping is in
  sender.join();
  EXPECT_EQ(got, 1);
  EXPECT_EQ(handled_on, std::this_thread::get_id());
  EXPECT_EQ(rx->Handle(0), 0);
}

TEST(InProcessBus, ThrowingHandlerIsRethrownAndTheRestStaysQueued) {
  InProcessHub hub;
  auto rx = hub.Connect(), tx = hub.Connect();
  int seen = 0;
  rx->Subscribe("BOOM", [](const ReceivedMessage&) { throw std::runtime_error("handler boom"); });
  rx->Subscribe(".*", [&](const ReceivedMessage&) { ++seen; });
  tx->Publish("BOOM", "b", 1);
  tx->Publish("OK", "o", 1);
  EXPECT_THROW(rx->Handle(0), std::runtime_error);
  EXPECT_EQ(seen, 1);  // the other handler still saw BOOM
  EXPECT_EQ(rx->Handle(0), 1);
  EXPECT_EQ(seen, 2);
  EXPECT_THROW(rx->Subscribe("([", [](const ReceivedMessage&) {}), std::invalid_argument);
}

TEST(InProcessBus, SeededDropIsAPureFunctionOfSeedReceiverSenderChannelAndIndex) {
  auto run = [](uint64_t seed) {
    InProcessHub hub;
    auto tx = hub.Connect(), rx = hub.Connect();
    rx->SetDrop(0.3, seed, "LOSSY");
    std::vector<int> kept;
    rx->Subscribe(".*", [&](const ReceivedMessage& m) {
      if (m.channel == "LOSSY") kept.push_back(*static_cast<const int*>(m.data));
    });
    for (int i = 0; i < 2000; ++i) {
      tx->Publish("LOSSY", &i, sizeof i);
      tx->Publish("SAFE", &i, sizeof i);
    }
    int handled = 0;
    while (const int got = rx->Handle(0)) handled += got;
    EXPECT_EQ(handled - static_cast<int>(kept.size()), 2000);  // every SAFE message arrived
    EXPECT_EQ(rx->dropped() + static_cast<int64_t>(kept.size()), 2000);
    return kept;
  };
  const std::vector<int> first = run(11), again = run(11), other = run(12);
  EXPECT_EQ(first, again);
  EXPECT_NE(first, other);
  EXPECT_GT(first.size(), 1200u);  // about 70 % of 2000 kept
  EXPECT_LT(first.size(), 1600u);
}

TEST(InProcessBus, CrashedEndpointIsDeafAndMuteAndThrowsFromThenOn) {
  InProcessHub hub;
  auto a = hub.Connect(), b = hub.Connect();
  int at_a = 0, at_b = 0;
  a->Subscribe(".*", [&](const ReceivedMessage&) { ++at_a; });
  b->Subscribe(".*", [&](const ReceivedMessage&) { ++at_b; });
  a->CrashAtPublish("GRAD", 3);
  EXPECT_TRUE(a->Publish("GRAD", "1", 1));
  EXPECT_TRUE(a->Publish("FLUX", "f", 1));  // other channels do not count
  EXPECT_TRUE(a->Publish("GRAD", "2", 1));
  EXPECT_THROW(a->Publish("GRAD", "3", 1), EndpointCrashed);
  EXPECT_TRUE(a->crashed());
  EXPECT_THROW(a->Publish("FLUX", "g", 1), EndpointCrashed);
  b->Publish("TO_A", "x", 1);
  EXPECT_THROW(a->Handle(0), EndpointCrashed);
  EXPECT_EQ(at_a, 0);
  EXPECT_EQ(b->Handle(0), 3);  // GRAD 1, FLUX f, GRAD 2: nothing after the crash
  EXPECT_EQ(at_b, 3);

  // Crash() from another thread wakes a Handle that is waiting.
  std::atomic<bool> threw{false};
  std::thread waiter([&] {
    try {
      b->Handle(-1);
    } catch (const EndpointCrashed&) {
      threw = true;
    }
  });
  b->Crash();
  waiter.join();
  EXPECT_TRUE(threw);
}

TEST(InProcessBus, InjectedBytesReachEverySubscribedEndpoint) {
  InProcessHub hub;
  auto a = hub.Connect(), b = hub.Connect();
  const std::vector<uint8_t> junk = {0xde, 0xad, 0xbe, 0xef};
  hub.Inject("PEV_GRADIENT", junk.data(), junk.size());  // nobody listens yet
  size_t at_a = 0, at_b = 0;
  a->Subscribe("PEV_.*", [&](const ReceivedMessage& m) { at_a += m.size; });
  b->Subscribe("PEV_GRADIENT", [&](const ReceivedMessage& m) { at_b += m.size; });
  hub.Inject("PEV_GRADIENT", junk.data(), junk.size());
  hub.Inject("OTHER", junk.data(), junk.size());
  EXPECT_EQ(a->Handle(0), 1);
  EXPECT_EQ(b->Handle(0), 1);
  EXPECT_EQ(at_a, junk.size());
  EXPECT_EQ(at_b, junk.size());
}

}  // namespace
}  // namespace pevsched
