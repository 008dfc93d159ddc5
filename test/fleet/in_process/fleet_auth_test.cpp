// The fleet under authentication (docs/security.md "Security"): every agent on an AuthBus, as the binaries
// run with security.auth: required. An authenticated fleet computes exactly what an
// unauthenticated one does; an intruder without the keys, replaying and forging what it hears,
// moves nothing; an insider holding one station's keys cannot commit, announce, speak as another
// or push an honest receiver's replay window.
#include <gtest/gtest.h>

#include <atomic>
#include <random>

#include "support/in_process_fleet.hpp"
#include "fleet/fleet_auth.hpp"
#include "transport/auth_bus.hpp"

#include "pev/flux_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"
#include "protocol/signal_record.hpp"

namespace pevsched::in_process_test {
namespace {

// One fleet's key files, dealt once per test binary (as pev-keygen would write them).
const std::vector<PartyKeys>& TestKeys(int stations) {
  static const std::vector<PartyKeys> keys = DealFleetKeys(stations, 1);
  EXPECT_EQ(keys.size(), static_cast<size_t>(stations) + 1);
  return keys;
}

// Seals as `f.sender` would, with whatever keys the forger holds: a tag for every party under
// `tag_keys`' pairwise keys, or a signature under `sign_key` on a signed channel.
std::vector<uint8_t> SealAs(const FleetChannels& ch, const std::string& channel, const std::vector<uint8_t>& plain,
                            const TrailerFields& f, const PartyKeys& tag_keys, const SignSecretKey& sign_key) {
  if (FleetSigned(ch, channel)) return SealSigned(channel, plain.data(), plain.size(), f, {}, sign_key);
  std::vector<std::pair<int32_t, const PairKey*>> to;
  for (int32_t p = 0; p <= tag_keys.stations; ++p)
    if (const PairKey* k = tag_keys.With(p)) to.emplace_back(p, k);
  return SealMacs(channel, plain.data(), plain.size(), f, to);
}

void ExpectAllOk(const FleetRun& r) {
  EXPECT_TRUE(r.errors.empty()) << Describe(r);
  EXPECT_EQ(r.grid.exit, ServiceExit::kOk) << Describe(r);
  EXPECT_EQ(r.benchmark.exit, ServiceExit::kOk) << Describe(r);
  for (size_t i = 0; i < r.stations.size(); ++i) EXPECT_EQ(r.stations[i].exit, ServiceExit::kOk) << "station " << i;
}

void ExpectSameOutcome(const FleetRun& a, const FleetRun& b) {
  EXPECT_EQ(a.grid.plan.x, b.grid.plan.x);
  EXPECT_EQ(a.grid.stats["f_final"].get<double>(), b.grid.stats["f_final"].get<double>());
  EXPECT_EQ(a.grid.stats["iterations"], b.grid.stats["iterations"]);
}

template <class T>
std::vector<uint8_t> Plain(const T& msg) {
  std::vector<uint8_t> buf(msg.getEncodedSize());
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

// The forgeries of issue 11, each well-formed for this horizon (lean, as the sender's own).
struct Forger {
  const FleetHorizon& h;

  int Active(int sender) const {
    int active = 0;
    for (int t = 0; t < h.problem.slots; ++t) active += h.problem.IsActive(sender, t) ? 1 : 0;
    return active;
  }
  pev::header_t Header(int sender, int iteration) const {
    pev::header_t hd{};
    hd.fleet_id = h.fleet_id;
    hd.horizon_id = h.horizon_id;
    hd.sender_id = sender;
    hd.iteration = iteration;
    hd.seq = 0;
    return hd;
  }
  // As the grid, z = +1e6, sent ahead of the real one: first come would be first kept.
  pev::gradient_t GridGradient(int iteration) const {
    pev::gradient_t g{};
    g.header = Header(h.stations, iteration);
    g.slots = h.problem.slots;
    g.num_active = g.num_spread = Active(h.stations);
    g.z.assign(g.num_active, 1e6);
    g.x.assign(g.num_active, 0.0);
    g.spread_hi.assign(g.num_active, 0.0);
    g.spread_lo.assign(g.num_active, 0.0);
    g.f = 0.0;
    g.finished = 0;
    g.num_echoes = 0;
    return g;
  }
  // Every edge of station 0 moved by -500 kW.
  pev::flux_t Flux(int iteration) const {
    pev::flux_t f{};
    f.header = Header(0, iteration);
    f.slots = h.problem.slots;
    f.num_active = Active(0);
    for (const Edge& e : h.graph.edges)
      if (e.i == 0) f.peer.push_back(e.j);
    f.num_edges = static_cast<int32_t>(f.peer.size());
    f.cumulative.assign(f.num_edges, std::vector<double>(f.num_active, -500.0));
    f.last = f.cumulative;
    return f;
  }
  pev::plan_t Plan(int sender) const {
    pev::plan_t p{};
    p.header = Header(sender, 0);
    p.slots = h.problem.slots;
    p.stations = h.stations;
    p.x.assign(h.stations, std::vector<double>(h.problem.slots, 11.0));
    p.s.assign(h.problem.slots, 0.0);
    p.balance_error_rel = p.projection_kw = p.projection_total_kw = 0.0;
    p.committed = pev::plan_t::COMMITTED;
    p.reason = "forged";
    return p;
  }
  pev::horizon_t Start(int sender) const {
    pev::horizon_t a{};
    a.header = Header(sender, 0);
    a.slots = h.problem.slots;
    a.available_kw.assign(h.problem.slots, 0.0);
    a.seed = 0;
    a.stations = h.stations;
    a.config_hash = h.config_hash;
    a.start = 1;
    a.present.assign(h.stations, 1);
    SetSignalRecord({}, &a);
    return a;
  }
};

TEST(FleetAuth, AuthenticatedFleetComputesExactlyWhatAnUnauthenticatedOneDoes) {
  const fs::path dir = Scratch("auth_same");
  const FleetProcess fp = LoadFleet(SmallFleet(60), dir / "plain_state");
  const FleetRun plain = RunFleet(fp, dir / "plain", dir / "plain_state");
  ExpectAllOk(plain);
  RunOptions o;
  o.keys = TestKeys(fp.horizon.stations);
  const FleetRun sealed = RunFleet(fp, dir / "sealed", dir / "sealed_state", o);
  ExpectAllOk(sealed);
  ExpectSameOutcome(sealed, plain);
  const DropCounters d = sealed.Drops();
  for (DropReason r : {DropReason::kBadMac, DropReason::kReplayed, DropReason::kUnauthorisedSender})
    EXPECT_EQ(d.Get(r), 0) << ToString(r) << " in " << nlohmann::json(d.ToMap(true)).dump();
  EXPECT_EQ(ReadJson(dir / "sealed" / "plan.json")["x_kw"], ReadJson(dir / "plain" / "plan.json")["x_kw"]);
}

TEST(FleetAuth, IntruderWithoutTheKeyReplayingAndForgingMovesNothing) {
  const fs::path dir = Scratch("auth_intruder");
  const FleetProcess fp = LoadFleet(SmallFleet(60), dir / "clean_state");
  const FleetHorizon& h = fp.horizon;
  RunOptions clean_options;
  clean_options.keys = TestKeys(h.stations);
  const FleetRun clean = RunFleet(fp, dir / "clean", dir / "clean_state", clean_options);
  ExpectAllOk(clean);

  RunOptions o = clean_options;
  const Forger forge{h};
  const FleetChannels& ch = fp.channels;
  o.intruder = [&](InProcessHub&, InProcessBus& bus, const std::atomic<bool>& stop) {
    // Under another fleet's keys: a trailer that looks right and is not.
    const std::vector<PartyKeys> other = DealFleetKeys(h.stations, 1);
    auto wrong_sealed = [&](const std::string& channel, const std::vector<uint8_t>& plain) {
      TrailerFields f;
      f.utime = FleetAuthPolicy(ch, h.graph, h.stations, h.stations, 2.0).clock_us();
      f.sender = h.stations;
      f.epoch = 1;
      return SealAs(ch, channel, plain, f, other.back(), *other.back().grid_secret);
    };
    auto send = [&](const std::string& channel, const std::vector<uint8_t>& b) { bus.Publish(channel, b.data(), b.size()); };
    // A forged start before the grid has said anything.
    send(ch.horizon, Plain(forge.Start(h.stations)));
    send(ch.horizon, wrong_sealed(ch.horizon, Plain(forge.Start(h.stations))));
    // Everything genuine it hears, kept to be replayed one iteration later.
    std::vector<std::pair<std::string, std::vector<uint8_t>>> heard, replay;
    int newest = -1, last_burst = -1;
    bus.Subscribe(".*", [&](const ReceivedMessage& m) {
      const auto* p = static_cast<const uint8_t*>(m.data);
      heard.emplace_back(m.channel, std::vector<uint8_t>(p, p + m.size));
      pev::gradient_t g;
      if (m.channel == ch.gradient && Decode(m, &g)) newest = std::max<int>(newest, g.header.iteration);
    });
    while (!stop) {
      bus.Handle(5);
      const int k = newest;
      if (k <= last_burst) continue;
      last_burst = k;
      for (const auto& [channel, bytes] : replay) send(channel, bytes);
      replay.swap(heard);
      heard.clear();
      send(ch.gradient, Plain(forge.GridGradient(k + 1)));
      send(ch.gradient, wrong_sealed(ch.gradient, Plain(forge.GridGradient(k + 1))));
      send(ch.flux, Plain(forge.Flux(k)));
      if (k % 10 == 5) {
        send(ch.plan, Plain(forge.Plan(h.stations)));
        send(ch.plan, wrong_sealed(ch.plan, Plain(forge.Plan(h.stations))));
      }
    }
  };
  const FleetRun r = RunFleet(fp, dir / "dirty", dir / "state", o);
  ExpectAllOk(r);
  ExpectSameOutcome(r, clean);
  EXPECT_EQ(ReadJson(dir / "dirty" / "plan.json")["x_kw"], ReadJson(dir / "clean" / "plan.json")["x_kw"]);
  for (int i = 0; i < h.stations; ++i) {
    EXPECT_GT(r.stations[i].drops.Get(DropReason::kBadMac), 0) << i;
    EXPECT_GT(r.stations[i].drops.Get(DropReason::kReplayed), 0) << i;
  }
  EXPECT_GT(r.grid.drops.Get(DropReason::kReplayed), 0);
  // Counted where the services report them.
  const nlohmann::json station_out = ReadJson(dir / "dirty" / "station_0.json");
  EXPECT_GT(station_out["messages_dropped"].value("bad_mac", 0), 0) << station_out["messages_dropped"].dump();
}

// Station 2's key file in the intruder's hands, on the fleet's own run: it signs a commit and
// an announcement with a key of its own making, puts the grid's id in a gradient it tags as
// itself, and tags gradients and fluxes as station 3 (far-ahead sequence numbers) with its
// own pairwise keys. Every receiver drops each, and the plan is the clean run's bit for bit:
// none of it moved a replay window or an allocation.
TEST(FleetAuth, InsiderWithOneStationsKeysCannotCommitAnnounceOrSpeakAsAnother) {
  const fs::path dir = Scratch("auth_insider");
  const FleetProcess fp = LoadFleet(SmallFleet(60), dir / "clean_state");
  const FleetHorizon& h = fp.horizon;
  RunOptions clean_options;
  clean_options.keys = TestKeys(h.stations);
  const FleetRun clean = RunFleet(fp, dir / "clean", dir / "clean_state", clean_options);
  ExpectAllOk(clean);

  RunOptions o = clean_options;
  const Forger forge{h};
  const FleetChannels& ch = fp.channels;
  const PartyKeys& stolen = TestKeys(h.stations)[2];
  ASSERT_FALSE(stolen.grid_secret.has_value());
  const SignSecretKey own_sign = *DealFleetKeys(1, 1).back().grid_secret;  // a key of its own making
  o.intruder = [&](InProcessHub&, InProcessBus& raw, const std::atomic<bool>& stop) {
    AuthBus bus(raw, stolen, FleetAuthPolicy(ch, h.graph, h.stations, 2, 2.0));
    int newest = -1, last_burst = -1;
    int64_t seq = int64_t{1} << 40;
    bus.Subscribe("^" + ch.gradient + "$", [&](const ReceivedMessage& m) {
      pev::gradient_t g;
      if (Decode(m, &g)) newest = std::max<int>(newest, g.header.iteration);
    });
    auto send = [&](const std::string& channel, const std::vector<uint8_t>& plain, int32_t sender) {
      const TrailerFields f{*bus.run(), seq++, FleetAuthPolicy(ch, h.graph, h.stations, 2, 2.0).clock_us(), sender, 1};
      const std::vector<uint8_t> b = SealAs(ch, channel, plain, f, stolen, own_sign);
      raw.Publish(channel, b.data(), b.size());
    };
    while (!stop) {
      bus.Handle(5);
      const int k = newest;
      if (k <= last_burst || !bus.run()) continue;
      last_burst = k;
      send(ch.plan, Plain(forge.Plan(h.stations)), h.stations);      // a commit, as the grid
      send(ch.horizon, Plain(forge.Start(h.stations)), h.stations);  // an announcement, as the grid
      send(ch.gradient, Plain(forge.GridGradient(k + 1)), 2);       // header says the grid
      pev::gradient_t as3 = forge.GridGradient(k + 1);
      as3.header.sender_id = 3;
      send(ch.gradient, Plain(as3), 3);  // as station 3, tagged with station 2's keys
      pev::flux_t flux3 = forge.Flux(k);
      flux3.header.sender_id = 3;
      send(ch.flux, Plain(flux3), 3);
    }
  };
  const FleetRun r = RunFleet(fp, dir / "dirty", dir / "state", o);
  ExpectAllOk(r);
  ExpectSameOutcome(r, clean);
  EXPECT_EQ(ReadJson(dir / "dirty" / "plan.json")["x_kw"], ReadJson(dir / "clean" / "plan.json")["x_kw"]);
  for (int i = 0; i < h.stations; ++i) {
    EXPECT_GT(r.stations[i].drops.Get(DropReason::kBadMac), 0) << i;
    // Station 2 itself holds no tag for its own id: what is sealed as 2 is not addressed to it.
    if (i != 2) {
      EXPECT_GT(r.stations[i].drops.Get(DropReason::kUnauthorisedSender), 0) << i;
    }
  }
  EXPECT_GT(r.grid.drops.Get(DropReason::kBadMac), 0);
  EXPECT_EQ(r.Drops().Get(DropReason::kReplayed), 0) << "no forgery may push a window past genuine messages";
}

}  // namespace
}  // namespace pevsched::in_process_test
