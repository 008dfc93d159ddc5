// Authentication under a Bus (src/transport/auth_bus.hpp): the trailer, the receive checks in
// their documented order, the run nonce, replay rejection, and the key file. Over an
// InProcessHub, so every test is a real publish and a real receive.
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

#include "messages.hpp"
#include "transport/auth_bus.hpp"
#include "protocol/codec.hpp"
#include "transport/fleet_key.hpp"
#include "transport/in_process_bus.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;
namespace fs = std::filesystem;

constexpr int32_t kGrid = 5;  // the authority, as the grid agent n of a 5-station fleet
const std::string kGradient = "PEV_GRADIENT", kPlan = "PEV_PLAN", kHorizonChannel = "PEV_HORIZON";

FleetSecret Secret(uint8_t fill) {
  FleetSecret s;
  s.fill(fill);
  return s;
}

// Stations and the grid may send gradients; only the grid sends plans and horizons.
AuthPolicy Policy(int32_t self, std::atomic<int64_t>* clock = nullptr) {
  AuthPolicy p;
  p.self = self;
  p.authority = kGrid;
  p.may_send = [](const std::string& channel, int32_t sender) {
    if (channel == kGradient) return sender >= 0 && sender <= kGrid;
    return sender == kGrid;
  };
  if (clock) p.clock_us = [clock] { return clock->load(); };
  return p;
}

std::vector<uint8_t> Bytes(const pev::gradient_t& g) { return Encode(g); }

// Every datagram `bus` hears, as an eavesdropper would keep it (trailer and all).
void Capture(Bus& bus, std::vector<std::vector<uint8_t>>* out) {
  bus.Subscribe(".*", [out](const ReceivedMessage& m) {
    const auto* p = static_cast<const uint8_t*>(m.data);
    out->emplace_back(p, p + m.size);
  });
}

// A receiver that keeps every payload its handlers are given.
struct Listener {
  std::unique_ptr<InProcessBus> raw;
  std::unique_ptr<AuthBus> bus;
  std::vector<std::vector<uint8_t>> got;

  Listener(InProcessHub& hub, const FleetSecret& secret, AuthPolicy policy) : raw(hub.Connect()) {
    bus = std::make_unique<AuthBus>(*raw, secret, std::move(policy));
    for (const std::string& ch : {kGradient, kPlan, kHorizonChannel})
      bus->Subscribe("^" + ch + "$", [this](const ReceivedMessage& m) {
        const auto* p = static_cast<const uint8_t*>(m.data);
        got.emplace_back(p, p + m.size);
      });
  }
  void Drain() {
    while (bus->Handle(0) > 0) {
    }
  }
  int64_t Drops(DropReason r) const { return bus->TransportDrops().Get(r); }
};

// The grid announces; the station adopts its run and then speaks; both hear exactly the bytes
// the other published, without the trailer.
TEST(AuthBus, RoundTripDeliversThePayloadAndTheStationAdoptsTheGridsRun) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Secret(1), Policy(kGrid));
  ASSERT_TRUE(grid.run().has_value());
  Listener station(hub, Secret(1), Policy(2));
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
      Seal(kGradient, payload.data(), payload.size(), TrailerFields{*grid.run(), 0, 0, kGrid}, SenderKeys(Secret(1)).For(kGrid));
  EXPECT_EQ(decoded.decode(sealed.data(), 0, static_cast<int>(sealed.size())), static_cast<int>(payload.size()));
}

// What an intruder without the secret can send, and what the receiver calls each.
TEST(AuthBus, ForgeriesAreDroppedByTypedReasonAndNeverReachAHandler) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Secret(1), Policy(kGrid));
  Listener station(hub, Secret(1), Policy(2));
  auto intruder = hub.Connect();
  const std::vector<uint8_t> genuine = Bytes(MakeGradient(kGrid, 0, 0));
  ASSERT_TRUE(grid.Publish(kGradient, genuine.data(), genuine.size()));
  station.Drain();
  ASSERT_EQ(station.got.size(), 1u);
  const RunNonce run = *grid.run();
  const int64_t now = Policy(0).clock_us();
  SenderKeys real(Secret(1)), wrong(Secret(2));

  // 1. Plain LCM bytes, as before authentication: no trailer.
  const std::vector<uint8_t> plain = Bytes(MakeGradient(kGrid, 1, 1));
  intruder->Publish(kGradient, plain.data(), plain.size());
  // 2. A trailer under another secret.
  const auto forged = Seal(kGradient, plain.data(), plain.size(), TrailerFields{run, 1, now, kGrid}, wrong.For(kGrid));
  intruder->Publish(kGradient, forged.data(), forged.size());
  // 3. A genuine message with one payload byte flipped.
  auto tampered = Seal(kGradient, plain.data(), plain.size(), TrailerFields{run, 7, now, kGrid}, real.For(kGrid));
  tampered[40] ^= 1;
  intruder->Publish(kGradient, tampered.data(), tampered.size());
  // 4. A genuine grid message moved to another channel the grid may use (the MAC covers it).
  const auto moved = Seal(kGradient, plain.data(), plain.size(), TrailerFields{run, 8, now, kGrid}, real.For(kGrid));
  intruder->Publish(kPlan, moved.data(), moved.size());
  station.Drain();
  EXPECT_EQ(station.Drops(DropReason::kBadMac), 4);
  EXPECT_EQ(station.got.size(), 1u);

  // 5. A station commits a plan, sealed with its own (valid) key: not its channel.
  const std::vector<uint8_t> plan = Encode(MakePlan());
  const auto insider = Seal(kPlan, plan.data(), plan.size(), TrailerFields{run, 0, now, 3}, real.For(3));
  intruder->Publish(kPlan, insider.data(), insider.size());
  // 6. A station speaking as another: its own key, another's header.sender_id.
  const std::vector<uint8_t> as_other = Bytes(MakeGradient(4, 1, 1));
  const auto spoof = Seal(kGradient, as_other.data(), as_other.size(), TrailerFields{run, 0, now, 3}, real.For(3));
  intruder->Publish(kGradient, spoof.data(), spoof.size());
  station.Drain();
  EXPECT_EQ(station.Drops(DropReason::kUnauthorisedSender), 2);
  EXPECT_EQ(station.got.size(), 1u);
}

// The MAC covers every field of the trailer, not only the payload: a genuinely sealed message
// with one byte of any field altered is a forgery. Each altered copy is sent before its
// original, and the original is then accepted: the alteration alone is what was dropped (the
// copy did not spend the original's sequence number, nor end the run).
TEST(AuthBus, AlteringAnyFieldOfAGenuinelySealedMessageIsABadMac) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Secret(1), Policy(kGrid));
  Listener station(hub, Secret(1), Policy(2));
  auto intruder = hub.Connect();
  const std::vector<uint8_t> first = Bytes(MakeGradient(kGrid, 0, 0));
  ASSERT_TRUE(grid.Publish(kGradient, first.data(), first.size()));
  station.Drain();
  ASSERT_EQ(station.got.size(), 1u);
  const RunNonce run = *grid.run();
  SenderKeys keys(Secret(1));
  const std::vector<uint8_t> body = Bytes(MakeGradient(kGrid, 1, 1));
  // Offsets into the trailer (auth_envelope.hpp): nonce 0, seq 16, utime 24, sender 32, magic 36,
  // MAC 40. Every byte of nonce, seq, utime and MAC; the sender's low byte (5 -> 4, a sender
  // that may send gradients: its other bytes name one that may not, dropped before the MAC);
  // one byte of the magic; and bytes of the body, first and last.
  std::vector<std::pair<std::string, size_t>> flips;
  for (size_t b = 0; b < 16; ++b) flips.emplace_back("nonce", body.size() + b);
  for (size_t b = 16; b < 32; ++b) flips.emplace_back(b < 24 ? "seq" : "utime", body.size() + b);
  flips.emplace_back("sender", body.size() + 35);
  flips.emplace_back("magic", body.size() + 36);
  for (size_t b = 40; b < kTrailerBytes; ++b) flips.emplace_back("mac", body.size() + b);
  flips.emplace_back("body", 8);  // past the fingerprint, so it still decodes as a gradient
  flips.emplace_back("body", body.size() - 1);
  int64_t seq = 100;
  for (const auto& [field, at] : flips) {
    const std::vector<uint8_t> sealed =
        Seal(kGradient, body.data(), body.size(), TrailerFields{run, seq++, Policy(0).clock_us(), kGrid}, keys.For(kGrid));
    std::vector<uint8_t> altered = sealed;
    altered[at] ^= 1;
    const int64_t bad_before = station.Drops(DropReason::kBadMac);
    const size_t got_before = station.got.size();
    intruder->Publish(kGradient, altered.data(), altered.size());
    station.Drain();
    EXPECT_EQ(station.Drops(DropReason::kBadMac), bad_before + 1) << field << " byte " << at - body.size();
    EXPECT_EQ(station.got.size(), got_before) << field << " byte " << at - body.size();
    intruder->Publish(kGradient, sealed.data(), sealed.size());
    station.Drain();
    EXPECT_EQ(station.got.size(), got_before + 1) << "the unaltered original of " << field << " byte " << at - body.size();
  }
  EXPECT_EQ(station.bus->TransportDrops().total(), static_cast<int64_t>(flips.size()))
      << "every altered copy dropped, and only as a bad MAC";
}

// A replay whose sequence number is rewritten to one never seen is no longer a replay but a
// forgery: the MAC covers seq, so the rewrite is a bad MAC, not a fresh message.
TEST(AuthBus, AReplayWithItsSeqRewrittenIsABadMac) {
  InProcessHub hub;
  auto grid_raw = hub.Connect();
  AuthBus grid(*grid_raw, Secret(1), Policy(kGrid));
  Listener station(hub, Secret(1), Policy(2));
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
    const size_t seq_at = c.size() - kTrailerBytes + kRunNonceBytes;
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
  AuthBus grid(*grid_raw, Secret(1), Policy(kGrid));
  Listener station(hub, Secret(1), Policy(2));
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
  AuthBus old_grid(*old_grid_raw, Secret(1), Policy(kGrid, &clock));
  auto old_tap = hub2.Connect();
  std::vector<std::vector<uint8_t>> old_run;
  Capture(*old_tap, &old_run);
  clock = clock - 60'000'000;  // recorded a minute ago
  const std::vector<uint8_t> g = Bytes(MakeGradient(kGrid, 5, 5));
  ASSERT_TRUE(old_grid.Publish(kGradient, g.data(), g.size()));
  while (old_tap->Handle(0) > 0) {
  }
  ASSERT_EQ(old_run.size(), 1u);
  Listener fresh(hub, Secret(1), Policy(1));  // a station that has not heard this run yet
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
  AuthBus grid(*grid_raw, Secret(1), Policy(kGrid));
  Listener station(hub, Secret(1), Policy(2));
  auto tap = hub.Connect();
  std::vector<std::vector<uint8_t>> captured;
  Capture(*tap, &captured);
  // Sealed by the grid but withheld from the station: publish on a hub it is not on.
  InProcessHub quiet;
  auto quiet_raw = quiet.Connect();
  AuthBus quiet_grid(*quiet_raw, Secret(1), Policy(kGrid));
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

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pev_key_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(KeyFile, WrittenWithMode0600ReadBackAndNeverReplaced) {
  const std::string path = (dir_ / "fleet.key").string();
  const KeyFileResult w = WriteFleetSecret(path);
  ASSERT_EQ(w.status, KeyFileStatus::kOk) << w.error;
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const KeyFileResult r = ReadFleetSecret(path);
  ASSERT_EQ(r.status, KeyFileStatus::kOk) << r.error;
  EXPECT_EQ(r.secret, w.secret);
  const KeyFileResult again = WriteFleetSecret(path);
  EXPECT_EQ(again.status, KeyFileStatus::kUnwritable);
  EXPECT_EQ(ReadFleetSecret(path).secret, w.secret) << "an existing key must never be replaced";
  // Two fresh keys differ (256 random bits).
  EXPECT_NE(WriteFleetSecret((dir_ / "other.key").string()).secret, w.secret);
}

TEST_F(KeyFile, ExposedMissingMalformedAndSymlinkedKeysAreRefusedByName) {
  const std::string path = (dir_ / "fleet.key").string();
  ASSERT_EQ(WriteFleetSecret(path).status, KeyFileStatus::kOk);
  for (mode_t mode : {0644, 0640, 0604, 0660}) {
    ::chmod(path.c_str(), mode);
    const KeyFileResult r = ReadFleetSecret(path);
    EXPECT_EQ(r.status, KeyFileStatus::kExposed) << std::oct << mode;
    EXPECT_NE(r.error.find(path), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("0600"), std::string::npos) << r.error;
  }
  ::chmod(path.c_str(), 0600);
  const std::string link = (dir_ / "link.key").string();
  fs::create_symlink(path, link);
  EXPECT_NE(ReadFleetSecret(link).status, KeyFileStatus::kOk);
  const KeyFileResult missing = ReadFleetSecret((dir_ / "none.key").string());
  EXPECT_EQ(missing.status, KeyFileStatus::kMissing);
  EXPECT_NE(missing.error.find("pev-keygen"), std::string::npos) << missing.error;
  for (const std::string& text : std::vector<std::string>{"", "abc\n", std::string(64, 'g') + "\n", std::string(66, 'a')}) {
    const fs::path bad = dir_ / "bad.key";
    fs::remove(bad);
    { std::ofstream(bad) << text; }
    ::chmod(bad.c_str(), 0600);
    EXPECT_EQ(ReadFleetSecret(bad.string()).status, KeyFileStatus::kMalformed) << text;
  }
}

}  // namespace
}  // namespace pevsched
