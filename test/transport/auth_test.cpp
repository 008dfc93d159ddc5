// Authentication under a Bus (src/transport/auth_bus.hpp): the trailer, the receive checks in
// their documented order, the run nonce and replay rejection. Over an InProcessHub, so every
// test is a real publish and a real receive.
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "auth_util.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;
using namespace pevsched::auth_test;

// The grid announces; the station adopts its run and then speaks; both hear exactly the bytes
// the other published, without the trailer.
TEST(AuthBus, RoundTripDeliversThePayloadAndTheStationAdoptsTheGridsRun) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Fleet()[kGrid], Policy(kGrid));
  ASSERT_TRUE(grid.run().has_value());
  Listener station(hub, Fleet()[2], Policy(2));
  EXPECT_FALSE(station.bus->run().has_value());
  const std::vector<uint8_t> before = Bytes(MakeGradient(2, 0, 0));
  EXPECT_FALSE(station.bus->Publish(kGradient, before.data(), before.size()))  // no run yet
      << "a station must not speak before it knows the run";

  const std::vector<uint8_t> payload = Bytes(MakeGradient(kGrid, 0, 0));
  ASSERT_TRUE(grid.Publish(kGradient, payload.data(), payload.size()));
  station.Drain();
  ASSERT_EQ(station.got.size(), 1u);
  EXPECT_EQ(station.got[0], payload);
  ASSERT_TRUE(station.bus->run().has_value());
  EXPECT_EQ(*station.bus->run(), *grid.run());

  std::vector<std::vector<uint8_t>> at_grid;
  grid.Subscribe("^" + kGradient + "$", [&](const ReceivedMessage& m) {
    const auto* p = static_cast<const uint8_t*>(m.data);
    at_grid.emplace_back(p, p + m.size);
  });
  const std::vector<uint8_t> reply = Bytes(MakeGradient(2, 0, 0));
  ASSERT_TRUE(station.bus->Publish(kGradient, reply.data(), reply.size()));
  while (grid.Handle(0) > 0) {
  }
  ASSERT_EQ(at_grid.size(), 1u);
  EXPECT_EQ(at_grid[0], reply);
  EXPECT_EQ(grid.TransportDrops().total(), 0);
  EXPECT_EQ(station.bus->TransportDrops().total(), 0);
  // The sealed bytes still decode with any LCM decoder of the type (the trailer follows).
  pev::gradient_t decoded;
  const std::vector<uint8_t> sealed =
      SealWith(kGradient, payload, TrailerFields{*grid.run(), 0, 0, kGrid, 1}, Fleet()[kGrid]);
  EXPECT_EQ(decoded.decode(sealed.data(), 0, static_cast<int>(sealed.size())), static_cast<int>(payload.size()));
}

// What an intruder without the keys, and an insider holding station 3's, can send, and what
// the receiver calls each.
TEST(AuthBus, ForgeriesAreDroppedByTypedReasonAndNeverReachAHandler) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Fleet()[kGrid], Policy(kGrid));
  Listener station(hub, Fleet()[2], Policy(2));
  auto intruder = hub.Connect();
  const std::vector<uint8_t> genuine = Bytes(MakeGradient(kGrid, 0, 0));
  ASSERT_TRUE(grid.Publish(kGradient, genuine.data(), genuine.size()));
  station.Drain();
  ASSERT_EQ(station.got.size(), 1u);
  const RunNonce run = *grid.run();
  const int64_t now = Policy(0).clock_us();

  // 1. Plain LCM bytes, as before authentication: no trailer.
  const std::vector<uint8_t> plain = Bytes(MakeGradient(kGrid, 1, 1));
  intruder->Publish(kGradient, plain.data(), plain.size());
  // 2. A trailer under another fleet's keys.
  const auto forged = SealWith(kGradient, plain, TrailerFields{run, 1, now, kGrid}, OtherFleet()[kGrid]);
  intruder->Publish(kGradient, forged.data(), forged.size());
  // 3. A genuine message with one payload byte flipped.
  auto tampered = SealWith(kGradient, plain, TrailerFields{run, 7, now, kGrid}, Fleet()[kGrid]);
  tampered[40] ^= 1;
  intruder->Publish(kGradient, tampered.data(), tampered.size());
  // 4. A genuine grid message moved to another channel the grid may use (tags cover it, and
  //    that channel wants the grid's signature).
  const auto moved = SealWith(kGradient, plain, TrailerFields{run, 8, now, kGrid}, Fleet()[kGrid]);
  intruder->Publish(kPlan, moved.data(), moved.size());
  station.Drain();
  EXPECT_EQ(station.Drops(DropReason::kBadMac), 4);
  EXPECT_EQ(station.got.size(), 1u);

  // 5. A station commits a plan, tagged with its own (valid) keys: not its channel.
  const std::vector<uint8_t> plan = Encode(MakePlan());
  const auto insider = SealWith(kPlan, plan, TrailerFields{run, 0, now, 3}, Fleet()[3]);
  intruder->Publish(kPlan, insider.data(), insider.size());
  // 6. A station speaking as another: its own keys, another's header.sender_id.
  const std::vector<uint8_t> as_other = Bytes(MakeGradient(4, 1, 1));
  const auto spoof = SealWith(kGradient, as_other, TrailerFields{run, 0, now, 3}, Fleet()[3]);
  intruder->Publish(kGradient, spoof.data(), spoof.size());
  station.Drain();
  EXPECT_EQ(station.Drops(DropReason::kUnauthorisedSender), 2);
  EXPECT_EQ(station.got.size(), 1u);

  // 7. Station 3 speaking as station 4 throughout (trailer and header), with its own keys: the
  //    tag for station 2 is not under the key 4 shares with 2.
  const auto as_four = SealWith(kGradient, as_other, TrailerFields{run, 0, now, 4}, Fleet()[3]);
  intruder->Publish(kGradient, as_four.data(), as_four.size());
  // 8. A commit signed as the grid by a key that is not the grid's (station 3 made one).
  const auto self_signed = SealWith(kPlan, plan, TrailerFields{run, 9, now, kGrid}, OtherFleet()[kGrid]);
  intruder->Publish(kPlan, self_signed.data(), self_signed.size());
  station.Drain();
  EXPECT_EQ(station.Drops(DropReason::kBadMac), 6);
  EXPECT_EQ(station.got.size(), 1u);
}

// The tag covers every field of the trailer, not only the payload: a genuinely sealed message
// with one byte of any field altered is a forgery. Each altered copy is sent before its
// original, and the original is then accepted: the alteration alone is what was dropped (the
// copy did not spend the original's sequence number, nor end the run).
TEST(AuthBus, AlteringAnyFieldOfAGenuinelySealedMessageIsDropped) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Fleet()[kGrid], Policy(kGrid));
  Listener station(hub, Fleet()[2], Policy(2));
  auto intruder = hub.Connect();
  const std::vector<uint8_t> first = Bytes(MakeGradient(kGrid, 0, 0));
  ASSERT_TRUE(grid.Publish(kGradient, first.data(), first.size()));
  station.Drain();
  ASSERT_EQ(station.got.size(), 1u);
  const RunNonce run = *grid.run();
  const std::vector<uint8_t> body = Bytes(MakeGradient(kGrid, 1, 1));
  // The grid tags for parties 0..5 (itself too, for the benchmark): a 120-byte blob, station
  // 2's entry at 40 (id 40, tag 44),
  // then the tail (auth_envelope.hpp): nonce 0, seq 16, utime 24, sender 32, epoch 36, kind
  // 40, blob size 44, magic 48. Every byte of nonce, seq, utime and station 2's tag; the
  // sender's low byte (5 -> 4, a sender that may send gradients); the low bytes of kind and
  // blob size; one of the magic; bytes of the body, first and last. Each is a bad MAC.
  const size_t blob = body.size(), tail = blob + 6 * kMacEntryBytes;
  std::vector<std::pair<std::string, size_t>> flips;
  for (size_t b = 0; b < 16; ++b) flips.emplace_back("nonce", tail + b);
  for (size_t b = 16; b < 32; ++b) flips.emplace_back(b < 24 ? "seq" : "utime", tail + b);
  flips.emplace_back("sender", tail + 35);
  flips.emplace_back("kind", tail + 43);
  flips.emplace_back("blob size", tail + 47);
  flips.emplace_back("magic", tail + 48);
  for (size_t b = 44; b < 60; ++b) flips.emplace_back("tag", blob + b);
  flips.emplace_back("body", 8);  // past the fingerprint, so it still decodes as a gradient
  flips.emplace_back("body", body.size() - 1);
  // And two that are not forgeries of a tag: the epoch (another key issue: revoked) and the
  // receiver id of station 2's entry (2 -> 3: no tag for station 2, not its message).
  flips.emplace_back("epoch", tail + 39);
  flips.emplace_back("receiver", blob + 43);
  int64_t seq = 100;
  for (const auto& [field, at] : flips) {
    const std::vector<uint8_t> sealed =
        SealWith(kGradient, body, TrailerFields{run, seq++, Policy(0).clock_us(), kGrid}, Fleet()[kGrid]);
    std::vector<uint8_t> altered = sealed;
    altered[at] ^= 1;
    const DropReason expected = field == "epoch" ? DropReason::kRevoked : DropReason::kBadMac;
    const int64_t bad_before = station.Drops(expected), unaddressed_before = station.bus->unaddressed();
    const size_t got_before = station.got.size();
    intruder->Publish(kGradient, altered.data(), altered.size());
    station.Drain();
    if (field == "receiver")
      EXPECT_EQ(station.bus->unaddressed(), unaddressed_before + 1);
    else
      EXPECT_EQ(station.Drops(expected), bad_before + 1) << field << " byte " << at;
    EXPECT_EQ(station.got.size(), got_before) << field << " byte " << at;
    intruder->Publish(kGradient, sealed.data(), sealed.size());
    station.Drain();
    EXPECT_EQ(station.got.size(), got_before + 1) << "the unaltered original of " << field << " byte " << at;
  }
  EXPECT_EQ(station.bus->TransportDrops().total(), static_cast<int64_t>(flips.size()) - 1)
      << "every altered copy dropped, as a bad MAC or (the epoch) revoked";
  EXPECT_EQ(station.Drops(DropReason::kRevoked), 1);
}

// A replay whose sequence number is rewritten to one never seen is no longer a replay but a
// forgery: the MAC covers seq, so the rewrite is a bad MAC, not a fresh message.
TEST(AuthBus, AReplayWithItsSeqRewrittenIsABadMac) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Fleet()[kGrid], Policy(kGrid));
  Listener station(hub, Fleet()[2], Policy(2));
  auto tap = hub.Connect();
  std::vector<std::vector<uint8_t>> captured;
  Capture(*tap, &captured);
  for (int k = 0; k < 3; ++k) {
    const std::vector<uint8_t> g = Bytes(MakeGradient(kGrid, k, k));
    ASSERT_TRUE(grid.Publish(kGradient, g.data(), g.size()));
  }
  station.Drain();
  while (tap->Handle(0) > 0) {
  }
  ASSERT_EQ(station.got.size(), 3u);
  ASSERT_EQ(captured.size(), 3u);
  int rewritten = 0;
  for (const auto& c : captured) {
    SealedView view;
    ASSERT_TRUE(SplitSealed(c.data(), c.size(), &view));
    std::vector<uint8_t> replay = c;
    const size_t seq_at = c.size() - kTailBytes + kRunNonceBytes;
    const int64_t fresh = view.fields.seq + 1000;  // far past every seq the grid has used
    for (int b = 0; b < 8; ++b) replay[seq_at + 7 - b] = static_cast<uint8_t>(static_cast<uint64_t>(fresh) >> (8 * b));
    SealedView check;
    ASSERT_TRUE(SplitSealed(replay.data(), replay.size(), &check));
    ASSERT_EQ(check.fields.seq, fresh) << "the rewrite must land on the seq field";
    tap->Publish(kGradient, replay.data(), replay.size());
    ++rewritten;
  }
  station.Drain();
  EXPECT_EQ(station.Drops(DropReason::kBadMac), rewritten);
  EXPECT_EQ(station.Drops(DropReason::kReplayed), 0);
  EXPECT_EQ(station.got.size(), 3u);
}

TEST(AuthBus, ReplaysOfThisRunAndOfAnotherRunAreRejected) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Fleet()[kGrid], Policy(kGrid));
  Listener station(hub, Fleet()[2], Policy(2));
  // Capture the grid's sealed bytes as an eavesdropper would.
  auto tap = hub.Connect();
  std::vector<std::vector<uint8_t>> captured;
  Capture(*tap, &captured);
  for (int k = 0; k < 3; ++k) {
    const std::vector<uint8_t> g = Bytes(MakeGradient(kGrid, k, k));
    ASSERT_TRUE(grid.Publish(kGradient, g.data(), g.size()));
  }
  station.Drain();
  while (tap->Handle(0) > 0) {
  }
  ASSERT_EQ(station.got.size(), 3u);
  ASSERT_EQ(captured.size(), 3u);
  // Replayed as captured: each sequence number was seen.
  for (const auto& c : captured) tap->Publish(kGradient, c.data(), c.size());
  station.Drain();
  EXPECT_EQ(station.Drops(DropReason::kReplayed), 3);
  EXPECT_EQ(station.got.size(), 3u);

  // Another run of the grid, sealed before this station's bus was made: another nonce, and
  // stamped too early to be adopted.
  std::atomic<int64_t> clock{Policy(0).clock_us()};
  InProcessHub hub2;
  auto old_grid_raw = hub2.Connect();
  AuthBus old_grid(*old_grid_raw, Fleet()[kGrid], Policy(kGrid, &clock));
  auto old_tap = hub2.Connect();
  std::vector<std::vector<uint8_t>> old_run;
  Capture(*old_tap, &old_run);
  clock = clock - 60'000'000;  // recorded a minute ago
  const std::vector<uint8_t> g = Bytes(MakeGradient(kGrid, 5, 5));
  ASSERT_TRUE(old_grid.Publish(kGradient, g.data(), g.size()));
  while (old_tap->Handle(0) > 0) {
  }
  ASSERT_EQ(old_run.size(), 1u);
  Listener fresh(hub, Fleet()[1], Policy(1));  // a station that has not heard this run yet
  tap->Publish(kGradient, old_run[0].data(), old_run[0].size());
  fresh.Drain();
  station.Drain();
  EXPECT_EQ(fresh.Drops(DropReason::kUnknownRun), 1) << "an old run must not be adopted";
  EXPECT_FALSE(fresh.bus->run().has_value());
  EXPECT_EQ(station.Drops(DropReason::kReplayed), 4) << "another run's nonce is a replay";
  EXPECT_EQ(station.got.size(), 3u);
}

// Datagrams on different groups arrive out of order; the window takes them once each.
TEST(AuthBus, ReorderedMessagesAreAcceptedOnceEach) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Fleet()[kGrid], Policy(kGrid));
  Listener station(hub, Fleet()[2], Policy(2));
  auto tap = hub.Connect();
  std::vector<std::vector<uint8_t>> captured;
  Capture(*tap, &captured);
  // Sealed by the grid but withheld from the station: publish on a hub it is not on.
  InProcessHub quiet;
  auto quiet_raw = quiet.Connect();
  AuthBus quiet_grid(*quiet_raw, Fleet()[kGrid], Policy(kGrid));
  auto quiet_tap = quiet.Connect();
  std::vector<std::vector<uint8_t>> sealed;
  Capture(*quiet_tap, &sealed);
  for (int k = 0; k < 10; ++k) {
    const std::vector<uint8_t> g = Bytes(MakeGradient(kGrid, k, k));
    ASSERT_TRUE(quiet_grid.Publish(kGradient, g.data(), g.size()));
  }
  while (quiet_tap->Handle(0) > 0) {
  }
  ASSERT_EQ(sealed.size(), 10u);
  for (int i : {9, 3, 0, 5, 1, 2, 8, 4, 7, 6, 3, 9}) tap->Publish(kGradient, sealed[i].data(), sealed[i].size());
  station.Drain();
  EXPECT_EQ(station.got.size(), 10u);
  EXPECT_EQ(station.Drops(DropReason::kReplayed), 2);
}

}  // namespace
}  // namespace pevsched
