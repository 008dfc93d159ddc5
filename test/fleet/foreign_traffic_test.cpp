// Property 5: foreign traffic on the fleet's bus is dropped and counted and moves no
// allocation: the plan equals a clean run's. Twice: with security.auth: off, the receive screen
// alone (another fleet, another horizon, a stale iteration, an unknown sender, undecodable
// bytes, NaN payloads); and with auth on (the default), an intruder without the key who also
// replays every sealed message it hears and forges the grid's commit: AuthBus drops it all.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "fleet_harness.hpp"
#include "fleet/fleet_groups.hpp"
#include "transport/auth_envelope.hpp"
#include "transport/lcm_group_bus.hpp"

#include "pev/flux_t.hpp"
#include "pev/plan_t.hpp"

namespace pevsched::fleet_test {
namespace {

// Marks our own forgeries: LCM delivers them back to us, and they must not pace the intruder.
constexpr int64_t kForgedSeq = -7777;

pev::gradient_t Forged(int64_t fleet, int64_t horizon, int sender, int iteration) {
  pev::gradient_t g;
  g.header.fleet_id = fleet;
  g.header.horizon_id = horizon;
  g.header.sender_id = sender;
  g.header.iteration = iteration;
  g.header.seq = kForgedSeq;
  g.slots = 96;
  g.z.assign(96, 1e3);  // would yank any allocation that accepted it
  g.x.assign(96, 50.0);
  g.num_active = g.num_spread = 96;  // the grid agent's: active in every slot
  g.spread_hi.assign(96, 0.0);
  g.spread_lo.assign(96, 0.0);
  g.f = 0.0;
  g.finished = 0;
  g.num_echoes = 0;
  return g;
}

void Publish(Bus& bus, const std::string& channel, const pev::gradient_t& g) {
  std::vector<uint8_t> buf(g.getEncodedSize());
  g.encode(buf.data(), 0, static_cast<int>(buf.size()));
  bus.Publish(channel, buf.data(), buf.size());
}

pev::plan_t ForgedPlan() {
  pev::plan_t p{};
  p.header = Forged(1, 64, 40, 0).header;  // as the grid agent
  p.slots = 96;
  p.stations = 40;
  p.x.assign(40, std::vector<double>(96, 11.0));
  p.s.assign(96, 0.0);
  p.balance_error_rel = p.projection_kw = p.projection_total_kw = 0.0;
  p.committed = pev::plan_t::COMMITTED;
  p.reason = "forged";
  return p;
}

// Runs a dirty horizon on `port` beside an intruder; `replay` also sends back, one iteration
// later, every sealed message it heard (a recording of this run) and forges the commit.
ShellRun RunWithIntruder(const fs::path& out, int port, const std::string& sets, bool replay) {
  std::atomic<bool> done{false};
  std::atomic<int> newest_iteration{-1};
  std::thread intruder([&] {
    // The intruder sits on the grid agent's gradient group, which every station joins (the
    // default fleet: 40 stations and the grid), and sends its junk fluxes on station 0's group.
    const auto groups = FleetGroups::For("udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0", 41);
    ASSERT_TRUE(groups.has_value());
    LcmGroupBus bus(groups->GradientUrl(40));
    bus.Route("PEV_FLUX", groups->FluxUrl(0));
    std::vector<std::vector<uint8_t>> heard, to_replay;
    bus.Subscribe("PEV_GRADIENT", [&](const ReceivedMessage& m) {
      pev::gradient_t g;
      if (Decode(m, &g) && g.header.seq != kForgedSeq) {
        newest_iteration = std::max<int>(newest_iteration, g.header.iteration);
        SealedView v;
        const auto* p = static_cast<const uint8_t*>(m.data);
        if (replay && SplitSealed(m.data, m.size, &v)) heard.emplace_back(p, p + m.size);
      }
    });
    std::mt19937 rng(5);
    int last_burst = -1;
    while (!done) {
      bus.Handle(5);
      // One burst per fleet iteration: foreign traffic, not a flood that overruns the kernel's
      // socket buffers (that would be real loss, which property 2 covers).
      const int k = newest_iteration;
      if (k <= last_burst) continue;
      last_burst = k;
      Publish(bus, "PEV_GRADIENT", Forged(99, 64, 3, k));      // another fleet
      Publish(bus, "PEV_GRADIENT", Forged(1, 65, 3, k));       // another horizon
      Publish(bus, "PEV_GRADIENT", Forged(1, 64, 999, k));     // unknown sender
      // Stale iteration: the fleet runs in lock step, so when anyone is at 10 nobody is at 2.
      if (k >= 10) Publish(bus, "PEV_GRADIENT", Forged(1, 64, 3, 1));
      pev::gradient_t nan = Forged(1, 64, 7, k + 1);
      nan.z[10] = std::nan("");
      Publish(bus, "PEV_GRADIENT", nan);                        // non-finite payload
      std::vector<uint8_t> junk(200 + rng() % 3000);
      for (auto& b : junk) b = static_cast<uint8_t>(rng());
      bus.Publish("PEV_GRADIENT", junk.data(), junk.size());   // undecodable bytes
      bus.Publish("PEV_FLUX", junk.data(), junk.size() / 2);
      if (!replay) continue;
      // Only authentication stops these: without it, the screen would take them.
      Publish(bus, "PEV_GRADIENT", Forged(1, 64, 40, k + 1));  // the grid's next decision, early
      for (const auto& m : to_replay) bus.Publish("PEV_GRADIENT", m.data(), m.size());
      to_replay.swap(heard);
      heard.clear();
      if (k % 20 == 5) PublishMessage(bus, "PEV_PLAN", ForgedPlan());  // on the home group
    }
  });
  const ShellRun dirty = RunHorizon(out, port, sets);
  done = true;
  intruder.join();
  return dirty;
}

TEST(FleetProperty5, ForeignTrafficIsDroppedCountedAndMovesNothing) {
  const fs::path dir = Scratch("foreign");
  const std::string sets = CommonSets(200) + " --round-timeout-ms 20000 --set security.auth=off";
  ASSERT_EQ(RunHorizon(dir / "clean", 21700, sets).code, 0);
  const ShellRun dirty = RunWithIntruder(dir / "dirty", 21800, sets, false);
  ASSERT_EQ(dirty.code, 0) << dirty.output;

  const nlohmann::json clean = ReadJson(dir / "clean" / "summary.json");
  const nlohmann::json s = ReadJson(dir / "dirty" / "summary.json");
  for (const char* reason : {"foreign_fleet", "foreign_horizon", "unknown_sender", "stale_iteration",
                             "non_finite", "undecodable"})
    EXPECT_GT(s["messages_dropped"].value(reason, 0), 0) << reason << " in " << s["messages_dropped"].dump();
  // Nothing moved: the plan is the clean run's, bit for bit.
  EXPECT_EQ(ReadJson(dir / "dirty" / "plan.json")["x_kw"], ReadJson(dir / "clean" / "plan.json")["x_kw"]);
  EXPECT_EQ(s["f_final"].get<double>(), clean["f_final"].get<double>());
  EXPECT_EQ(s["iterations"], clean["iterations"]);
  // Neither run went on at a round timeout: no edge was absent, so bit equality is the claim.
  EXPECT_EQ(clean["timed_out_rounds"].get<int64_t>(), 0);
  EXPECT_EQ(s["timed_out_rounds"].get<int64_t>(), 0);
}

// The default: authenticated. The clean run is unauthenticated, so this also shows that
// authentication changes no number.
TEST(FleetProperty5, IntruderWithoutTheKeyForgingAndReplayingMovesNothing) {
  const fs::path dir = Scratch("intruder");
  const std::string sets = CommonSets(200) + " --round-timeout-ms 20000";
  ASSERT_EQ(RunHorizon(dir / "clean", 24600, sets + " --set security.auth=off").code, 0);
  const ShellRun dirty = RunWithIntruder(dir / "dirty", 24700, sets, true);
  ASSERT_EQ(dirty.code, 0) << dirty.output;
  const nlohmann::json clean = ReadJson(dir / "clean" / "summary.json");
  const nlohmann::json s = ReadJson(dir / "dirty" / "summary.json");
  for (const char* reason : {"bad_mac", "replayed"})
    EXPECT_GT(s["messages_dropped"].value(reason, 0), 0) << reason << " in " << s["messages_dropped"].dump();
  // The screen never saw the forgeries: AuthBus dropped them first.
  for (const char* reason : {"foreign_fleet", "foreign_horizon", "non_finite", "undecodable"})
    EXPECT_EQ(s["messages_dropped"].value(reason, 0), 0) << reason << " in " << s["messages_dropped"].dump();
  EXPECT_EQ(ReadJson(dir / "dirty" / "plan.json")["x_kw"], ReadJson(dir / "clean" / "plan.json")["x_kw"]);
  EXPECT_EQ(s["f_final"].get<double>(), clean["f_final"].get<double>());
  EXPECT_EQ(s["iterations"], clean["iterations"]);
  // Neither run went on at a round timeout: no edge was absent, so bit equality is the claim.
  EXPECT_EQ(clean["timed_out_rounds"].get<int64_t>(), 0);
  EXPECT_EQ(s["timed_out_rounds"].get<int64_t>(), 0);
  // The stations applied the grid's plan, not the forged 11 kW everywhere.
  for (int i = 0; i < 40; ++i) {
    const nlohmann::json st = ReadJson(dir / "dirty" / ("station_" + std::to_string(i) + ".json"));
    EXPECT_EQ(st["planned_kw"], ReadJson(dir / "dirty" / "plan.json")["x_kw"][i][0]) << i;
  }
}

}  // namespace
}  // namespace pevsched::fleet_test
