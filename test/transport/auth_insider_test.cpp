// What one station's key file lets its holder do (src/transport/auth_bus.hpp): speak as itself
// and nothing more. It cannot speak as another station, nor sign as the grid, and its
// forgeries, whatever sequence numbers they carry, do not move an honest receiver's replay
// window. The grid's revocation list, signed into what the grid signs, shuts a station out.
#include <gtest/gtest.h>

#include "auth_util.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;
using namespace pevsched::auth_test;

// The run started: the grid has spoken once and station 2 adopted its nonce.
struct Started {
  InProcessHub hub;
  std::unique_ptr<InProcessBus> grid_raw = hub.Connect(), intruder = hub.Connect();
  AuthBus grid{*grid_raw, Fleet()[kGrid], Policy(kGrid)};
  Listener station{hub, Fleet()[2], Policy(2)};

  Started() {
    const std::vector<uint8_t> first = Bytes(MakeGradient(kGrid, 0, 0));
    grid.Publish(kGradient, first.data(), first.size());
    station.Drain();
  }
  TrailerFields At(int64_t seq, int32_t sender) const { return TrailerFields{*grid.run(), seq, Policy(0).clock_us(), sender, 1}; }
  void Send(const std::string& channel, const std::vector<uint8_t>& sealed) {
    intruder->Publish(channel, sealed.data(), sealed.size());
    station.Drain();
  }
};

// Issue 23's measurement: forgeries with high sequence numbers made 182 genuine messages drop
// as replayed. Station 3 forges as station 4 with seq 10^9; station 4's genuine seq 0..4 still
// arrive, and station 3's own message (what it may say) arrives too.
TEST(AuthInsider, ForgeriesAsAnotherStationNeitherArriveNorMoveItsWindow) {
  Started s;
  ASSERT_EQ(s.station.got.size(), 1u);
  for (int64_t k = 0; k < 5; ++k)
    s.Send(kGradient, SealWith(kGradient, Bytes(MakeGradient(4, 1, 1)), s.At(1'000'000'000 + k, 4), Fleet()[3]));
  EXPECT_EQ(s.station.Drops(DropReason::kBadMac), 5);
  for (int64_t k = 0; k < 5; ++k)
    s.Send(kGradient, SealWith(kGradient, Bytes(MakeGradient(4, 1, 1)), s.At(k, 4), Fleet()[4]));
  EXPECT_EQ(s.station.Drops(DropReason::kReplayed), 0);
  s.Send(kGradient, SealWith(kGradient, Bytes(MakeGradient(3, 1, 1)), s.At(0, 3), Fleet()[3]));
  EXPECT_EQ(s.station.got.size(), 7u) << "the grid's, station 4's five and station 3's own";
  EXPECT_EQ(s.station.bus->TransportDrops().total(), 5);
}

// Station 3 signs a horizon and a commit as the grid with a key it made: a bad signature. Nor
// can it revoke anyone: a list rides only on the grid's signature.
TEST(AuthInsider, AStationCannotSignAsTheGrid) {
  Started s;
  const std::vector<uint8_t> plan = Encode(MakePlan());
  PartyKeys made = Fleet()[3];
  made.grid_secret = OtherFleet()[kGrid].grid_secret;  // a signing key of its own making
  s.Send(kPlan, SealWith(kPlan, plan, s.At(50, kGrid), made, {4}));
  s.Send(kHorizonChannel, SealWith(kHorizonChannel, plan, s.At(51, kGrid), made, {4}));
  EXPECT_EQ(s.station.Drops(DropReason::kBadMac), 2);
  EXPECT_FALSE(s.station.bus->IsRevoked(4));
  // The grid's own signature is accepted, the payload delivered as published.
  ASSERT_TRUE(s.grid.Publish(kPlan, plan.data(), plan.size()));
  s.station.Drain();
  ASSERT_EQ(s.station.got.size(), 2u);
  EXPECT_EQ(s.station.got[1], plan);
}

// The grid's file revokes station 3: the grid refuses it (counted), signs the list into its
// commit, and from then on station 2 refuses 3 too, and station 3, hearing itself revoked,
// publishes nothing.
TEST(AuthInsider, ARevokedStationIsRefusedByTheGridAndOnceTheGridHasSignedItByEveryone) {
  PartyKeys grid_file = Fleet()[kGrid];
  grid_file.revoked = {3};
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, grid_file, Policy(kGrid));
  Listener station(hub, Fleet()[2], Policy(2)), revoked(hub, Fleet()[3], Policy(3));
  std::vector<std::vector<uint8_t>> at_grid;
  grid.Subscribe("^" + kGradient + "$", [&](const ReceivedMessage& m) {
    at_grid.emplace_back(static_cast<const uint8_t*>(m.data), static_cast<const uint8_t*>(m.data) + m.size);
  });
  const std::vector<uint8_t> g = Bytes(MakeGradient(kGrid, 0, 0));
  ASSERT_TRUE(grid.Publish(kGradient, g.data(), g.size()));
  station.Drain();
  revoked.Drain();
  const std::vector<uint8_t> from3 = Bytes(MakeGradient(3, 0, 0));
  ASSERT_TRUE(revoked.bus->Publish(kGradient, from3.data(), from3.size())) << "it has not heard the list yet";
  while (grid.Handle(0) > 0) {
  }
  station.Drain();
  EXPECT_TRUE(at_grid.empty());
  EXPECT_EQ(grid.TransportDrops().Get(DropReason::kRevoked), 1);
  ASSERT_EQ(station.got.size(), 2u) << "before the grid's signed word, station 2 still hears 3";

  const std::vector<uint8_t> plan = Encode(MakePlan());
  ASSERT_TRUE(grid.Publish(kPlan, plan.data(), plan.size()));
  station.Drain();
  revoked.Drain();
  EXPECT_TRUE(station.bus->IsRevoked(3));
  EXPECT_FALSE(station.bus->IsRevoked(2));
  EXPECT_FALSE(revoked.bus->Publish(kGradient, from3.data(), from3.size())) << "a revoked station falls silent";
  // Its files still tag correctly; whoever holds them is refused by name.
  auto tap = hub.Connect();
  const std::vector<uint8_t> forced =
      SealWith(kGradient, from3, TrailerFields{*grid.run(), 1, Policy(0).clock_us(), 3, 1}, Fleet()[3]);
  tap->Publish(kGradient, forced.data(), forced.size());
  station.Drain();
  EXPECT_EQ(station.Drops(DropReason::kRevoked), 1);
  EXPECT_EQ(station.got.size(), 3u) << "the grid's gradient, station 3's first, the plan";
}

// Rotation: files of another key epoch are refused, whoever holds them.
TEST(AuthInsider, MessagesSealedUnderAnotherEpochAreRefused) {
  Started s;
  TrailerFields f = s.At(0, 4);
  f.epoch = 7;  // a file issued at another rotation
  s.Send(kGradient, SealWith(kGradient, Bytes(MakeGradient(4, 1, 1)), f, Fleet()[4]));
  EXPECT_EQ(s.station.Drops(DropReason::kRevoked), 1);
  s.Send(kGradient, SealWith(kGradient, Bytes(MakeGradient(4, 1, 1)), s.At(0, 4), Fleet()[4]));
  EXPECT_EQ(s.station.got.size(), 2u) << "the same message under the current epoch arrives";
}

}  // namespace
}  // namespace pevsched
