#include "fleet/intruder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <random>
#include <set>
#include <vector>

#include "fleet/fleet_groups.hpp"
#include "transport/auth_envelope.hpp"
#include "protocol/codec.hpp"
#include "transport/lcm_group_bus.hpp"

#include "pev/flux_t.hpp"
#include "pev/gradient_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"
#include "protocol/signal_record.hpp"

namespace pevsched {
namespace {

// Marks our own forgeries: LCM delivers them back to us, and they must not pace the intruder.
constexpr int64_t kForgedSeq = -7777;

pev::gradient_t Forged(int64_t fleet, int64_t horizon, int sender, int iteration, int slots) {
  pev::gradient_t g;
  g.header.fleet_id = fleet;
  g.header.horizon_id = horizon;
  g.header.sender_id = sender;
  g.header.iteration = iteration;
  g.header.seq = kForgedSeq;
  g.slots = slots;
  g.z.assign(slots, 1e3);  // would yank any allocation that accepted it
  g.x.assign(slots, 50.0);
  g.num_active = g.num_spread = slots;  // the grid agent's: active in every slot
  g.spread_hi.assign(slots, 0.0);
  g.spread_lo.assign(slots, 0.0);
  g.f = 0.0;
  g.finished = 0;
  g.num_echoes = 0;
  return g;
}

// Published raw (not through PublishMessage's checks): a forgery need not be well formed.
void PublishRaw(Bus& bus, const std::string& channel, const pev::gradient_t& g) {
  std::vector<uint8_t> buf(g.getEncodedSize());
  g.encode(buf.data(), 0, static_cast<int>(buf.size()));
  bus.Publish(channel, buf.data(), buf.size());
}

pev::plan_t ForgedPlan(int64_t fleet, int64_t horizon, int stations, int slots) {
  pev::plan_t p{};
  p.header = Forged(fleet, horizon, stations, 0, slots).header;  // as the grid agent
  p.slots = slots;
  p.stations = stations;
  p.x.assign(stations, std::vector<double>(slots, kIntruderPlanKw));
  p.s.assign(slots, 0.0);
  p.balance_error_rel = p.projection_kw = p.projection_total_kw = 0.0;
  p.committed = pev::plan_t::COMMITTED;
  p.reason = "forged";
  return p;
}

pev::horizon_t ForgedHorizon(int64_t fleet, int64_t horizon, int stations, int slots) {
  pev::horizon_t a{};
  a.header = Forged(fleet, horizon, stations, 0, slots).header;  // as the grid
  a.slots = slots;
  a.available_kw.assign(slots, 1e4);
  a.stations = stations;
  a.start = 1;
  a.present.assign(stations, 1);
  SetSignalRecord({}, &a);
  return a;
}

template <class T>
std::vector<uint8_t> Plain(const T& msg) {
  std::vector<uint8_t> buf(msg.getEncodedSize());
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

// What the stolen file lets its holder seal: tags for every party it shares a key with, or a
// signature under a key it made itself (it holds none of the grid's).
struct InsiderSeal {
  const PartyKeys& keys;
  SignSecretKey own_sign = *DealFleetKeys(1, 1).back().grid_secret;
  int64_t seq = int64_t{1} << 40;  // far ahead of any genuine sender's

  std::vector<uint8_t> Tagged(const std::string& channel, const std::vector<uint8_t>& plain, const RunNonce& run,
                              int32_t as) {
    std::vector<std::pair<int32_t, const PairKey*>> to;
    for (int32_t p = 0; p <= keys.stations; ++p)
      if (const PairKey* k = keys.With(p)) to.emplace_back(p, k);
    return SealMacs(channel, plain.data(), plain.size(), Fields(run, as), to);
  }
  std::vector<uint8_t> Signed(const std::string& channel, const std::vector<uint8_t>& plain, const RunNonce& run) {
    return SealSigned(channel, plain.data(), plain.size(), Fields(run, keys.stations), {}, own_sign);
  }
  TrailerFields Fields(const RunNonce& run, int32_t as) {
    const int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                            std::chrono::system_clock::now().time_since_epoch()).count();
    return TrailerFields{run, seq++, now, as, keys.epoch};
  }
};

// One burst of the insider's attempts on run `run` of horizon h: each must be dropped.
int64_t InsiderBurst(Bus& bus, InsiderSeal& seal, const RunNonce& run, int64_t fleet, int64_t h, int k, int slots,
                     bool as_itself) {
  const PartyKeys& keys = seal.keys;
  const int grid = keys.stations, other = (keys.party + 1) % keys.stations;
  auto send = [&](const std::string& channel, const std::vector<uint8_t>& b) { bus.Publish(channel, b.data(), b.size()); };
  send("PEV_HORIZON", seal.Signed("PEV_HORIZON", Plain(ForgedHorizon(fleet, h, grid, slots)), run));
  send("PEV_PLAN", seal.Signed("PEV_PLAN", Plain(ForgedPlan(fleet, h, grid, slots)), run));
  pev::plan_t own = ForgedPlan(fleet, h, grid, slots);
  own.header.sender_id = keys.party;
  send("PEV_PLAN", seal.Tagged("PEV_PLAN", Plain(own), run, keys.party));
  pev::gradient_t g = Forged(fleet, h, other, k + 1, slots);
  send("PEV_GRADIENT", seal.Tagged("PEV_GRADIENT", Plain(g), run, other));
  pev::flux_t f{};
  f.header = g.header;
  f.slots = slots;
  send("PEV_FLUX", seal.Tagged("PEV_FLUX", Plain(f), run, other));
  if (!as_itself) return 5;
  g.header.sender_id = keys.party;
  send("PEV_GRADIENT", seal.Tagged("PEV_GRADIENT", Plain(g), run, keys.party));
  send("PEV_PROBLEM", seal.Tagged("PEV_PROBLEM", Plain(g), run, keys.party));  // refused before it is decoded
  return 7;
}

// The run a genuine message belongs to: its run nonce when sealed, else its horizon.
struct RunTracker {
  std::set<RunNonce> nonces_seen;
  RunNonce current{};
  int64_t horizon = -1, fleet = 1;
  int slots = 96;
};

}  // namespace

bool RunIntruder(const IntruderOptions& o, const std::atomic<bool>& stop, IntruderStats* stats) {
  const int grid = o.stations;
  const auto groups = FleetGroups::For(o.url, o.stations + 1);
  if (!groups) return false;
  LcmGroupBus bus(groups->GradientUrl(grid));
  if (!bus.good()) return false;
  bus.Route("PEV_FLUX", groups->FluxUrl(0));  // junk fluxes on station 0's group
  bus.Route("PEV_PROBLEM", groups->HomeUrl());  // the insider's, where the grid hears problems
  RunTracker run;
  int newest_iteration = -1, last_burst = -1;
  std::vector<std::vector<uint8_t>> heard, to_replay;
  std::set<std::pair<int32_t, int64_t>> run_copies;  // (sender, seq) of this run's sealed messages recorded
  std::deque<std::pair<RunNonce, std::vector<uint8_t>>> archive;  // sealed, of any run
  bus.Subscribe("PEV_GRADIENT", [&](const ReceivedMessage& m) {
    pev::gradient_t g;
    if (!Decode(m, &g) || g.header.seq == kForgedSeq) return;
    SealedView v;
    const bool sealed = SplitSealed(m.data, m.size, &v);
    // A fresh nonce (or, without auth, a later horizon) is a new run; a known old nonce is one
    // of our own replays heard back, and must not pace us.
    const bool fresh = sealed ? run.nonces_seen.insert(v.fields.nonce).second : g.header.horizon_id > run.horizon;
    if (fresh) {
      run.current = v.fields.nonce;
      run.horizon = g.header.horizon_id;
      run.fleet = g.header.fleet_id;
      run.slots = g.slots;
      newest_iteration = last_burst = -1;
      heard.clear();
      to_replay.clear();
      run_copies.clear();
      ++stats->runs_heard;
    }
    if (sealed ? v.fields.nonce != run.current : g.header.horizon_id != run.horizon) return;
    newest_iteration = std::max<int>(newest_iteration, g.header.iteration);
    // Record each genuine message once: not our replays heard back, which would make every
    // burst resend all the ones before it.
    if (o.replay && sealed && run_copies.insert({v.fields.sender, v.fields.seq}).second) {
      const auto* p = static_cast<const uint8_t*>(m.data);
      heard.emplace_back(p, p + m.size);
      archive.emplace_back(v.fields.nonce, heard.back());
      if (static_cast<int>(archive.size()) > o.archive) archive.pop_front();
    }
  });
  std::mt19937 rng(o.seed);
  std::optional<InsiderSeal> insider;
  if (o.stolen) insider.emplace(InsiderSeal{*o.stolen});
  while (!stop) {
    bus.Handle(5);
    // One burst per fleet iteration: foreign traffic, not a flood that overruns the kernel's
    // socket buffers (that would be real loss, which property 2 covers).
    const int k = newest_iteration;
    if (k <= last_burst) continue;
    last_burst = k;
    ++stats->bursts;
    const int64_t f = run.fleet, h = run.horizon;
    const int n = run.slots;
    PublishRaw(bus, "PEV_GRADIENT", Forged(f + 98, h, 3, k, n));  // another fleet
    PublishRaw(bus, "PEV_GRADIENT", Forged(f, h + 1, 3, k, n));   // another horizon
    PublishRaw(bus, "PEV_GRADIENT", Forged(f, h, 999, k, n));     // unknown sender
    stats->forged += 3;
    // Stale iteration: the fleet runs in lock step, so when anyone is at 10 nobody is at 2.
    if (k >= 10) { PublishRaw(bus, "PEV_GRADIENT", Forged(f, h, 3, 1, n)); ++stats->forged; }
    pev::gradient_t nan = Forged(f, h, 7 % std::max(grid, 1), k + 1, n);
    nan.z[std::min(10, n - 1)] = std::nan("");
    PublishRaw(bus, "PEV_GRADIENT", nan);  // non-finite payload
    ++stats->forged;
    std::vector<uint8_t> junk(200 + rng() % 3000);
    for (auto& b : junk) b = static_cast<uint8_t>(rng());
    bus.Publish("PEV_GRADIENT", junk.data(), junk.size());  // undecodable bytes
    bus.Publish("PEV_FLUX", junk.data(), junk.size() / 2);
    stats->junk += 2;
    if (insider && run.nonces_seen.count(run.current) > 0)
      stats->insider_forged += InsiderBurst(bus, *insider, run.current, f, h, k, n, o.speak_as_itself);
    if (!o.replay) continue;
    // Only authentication stops these: without it, the screen would take them.
    PublishRaw(bus, "PEV_GRADIENT", Forged(f, h, grid, k + 1, n));  // the grid's next decision, early
    ++stats->forged;
    for (const auto& m : to_replay) bus.Publish("PEV_GRADIENT", m.data(), m.size());
    stats->replayed_this_run += static_cast<int64_t>(to_replay.size());
    to_replay.swap(heard);
    heard.clear();
    // Recordings of earlier runs of the day: genuine MACs, another nonce.
    for (int i = 0; i < 4 && !archive.empty(); ++i) {
      const auto& [nonce, bytes] = archive[rng() % archive.size()];
      if (nonce == run.current) continue;
      bus.Publish("PEV_GRADIENT", bytes.data(), bytes.size());
      ++stats->replayed_earlier;
    }
    if (k % 20 == 5) {  // on the home group
      PublishMessage(bus, "PEV_PLAN", ForgedPlan(f, h, grid, n));
      ++stats->forged;
      ++stats->plans_forged;
    }
  }
  return true;
}

}  // namespace pevsched
