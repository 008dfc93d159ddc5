// The malformed messages of issue 11 that crashed every station (a plan_t with stations = 0,
// a horizon_t with present = [], a benchmark_t with agents = 0, a non-UTF-8 criterion): each
// decodes and is well formed on its own, but disagrees with the announced n and T or with
// what a string may hold. FleetInbox, the fleet's one receive screen, must drop and count
// each, and keep nothing a reader could index with the announced n and T.
#include <string>

#include <gtest/gtest.h>

#include "fleet/fleet_inbox.hpp"
#include "transport/lcm_bus.hpp"
#include "transport/messages.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;

// 3 stations and the grid agent 3, T = 2, over memq.
class InboxShape : public ::testing::Test {
 protected:
  InboxShape() : bus_("memq://") {
    id_.fleet_id = kFleet;
    id_.horizon_id = kHorizon;
    id_.self = 0;
    id_.agents = 4;
    id_.slots = 2;
    inbox_ = std::make_unique<FleetInbox>(bus_, channels_, id_, NegotiationOptions{});
  }
  template <class T>
  void Deliver(const std::string& channel, const T& msg) {
    ASSERT_TRUE(PublishMessage(bus_, channel, msg));
    while (bus_.Handle(0) > 0) {
    }
  }
  int64_t Dropped(DropReason r) const { return inbox_->drops().Get(r); }

  LcmBus bus_;
  FleetChannels channels_;
  InboxIdentity id_;
  std::unique_ptr<FleetInbox> inbox_;
};

TEST_F(InboxShape, APlanOfNoStationsIsDroppedAsBadShapeAndNotKept) {
  pev::plan_t p = MakePlan();
  p.header.sender_id = 3;
  p.stations = 0;
  p.x.clear();
  Deliver(channels_.plan, p);
  EXPECT_EQ(Dropped(DropReason::kBadShape), 1);
  EXPECT_FALSE(inbox_->Plan().has_value());
  // The control: the same plan with the announced 3 stations is kept.
  p.stations = 3;
  p.x = Grid(3, 2, 3.0);
  p.header.seq += 1;
  Deliver(channels_.plan, p);
  ASSERT_TRUE(inbox_->Plan().has_value());
  EXPECT_EQ(inbox_->Plan()->x.size(), 3u);
}

TEST_F(InboxShape, AHorizonWithoutPresenceFlagsIsDroppedAsBadShape) {
  pev::horizon_t h = MakeHorizon();
  h.header.sender_id = 3;
  h.slots = 2;
  h.available_kw = Ramp(2, 100.0);
  SetSignalRecord({}, &h);  // the per-slot signal record, for 2 slots
  h.stations = 0;
  h.present.clear();
  Deliver(channels_.horizon, h);
  EXPECT_EQ(Dropped(DropReason::kBadShape), 1);
  EXPECT_FALSE(inbox_->LatestHorizon().has_value());
  h.stations = 3;
  h.present = {1, 1, 1};
  h.header.seq += 1;
  Deliver(channels_.horizon, h);
  ASSERT_TRUE(inbox_->LatestHorizon().has_value());
  EXPECT_EQ(inbox_->LatestHorizon()->present.size(), 3u);
}

TEST_F(InboxShape, ABenchmarkOfNoAgentsIsDroppedAsBadShape) {
  pev::benchmark_t b = MakeBenchmark();
  b.agents = 0;
  b.x_star.clear();
  Deliver(channels_.benchmark, b);
  EXPECT_EQ(Dropped(DropReason::kBadShape), 1);
  EXPECT_FALSE(inbox_->Benchmark().has_value());
  b.agents = 4;
  b.x_star = Grid(4, 2, 4.0);
  b.header.seq += 1;
  Deliver(channels_.benchmark, b);
  ASSERT_TRUE(inbox_->Benchmark().has_value());
  EXPECT_EQ(inbox_->Benchmark()->x_star.size(), 4u);
}

TEST_F(InboxShape, ANonUtf8PlanReasonIsDroppedAsOutOfRange) {
  pev::plan_t p = MakePlan();
  p.header.sender_id = 3;
  p.reason = std::string("committed\xff\xfe", 11);
  Deliver(channels_.plan, p);
  EXPECT_EQ(Dropped(DropReason::kOutOfRange), 1);
  EXPECT_FALSE(inbox_->Plan().has_value());
}

}  // namespace
}  // namespace pevsched
