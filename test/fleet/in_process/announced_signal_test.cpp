// One signal per horizon (docs/openadr.md "One signal per horizon"): every process reads the
// signal file on its own, so a poll can land between the grid's read and a station's. Here the
// file changes between the two reads (another cap event and another price, for stations whose
// tariff is grid_signal); the stations must plan with what the grid announced, so the fleet's
// run is the simulator's on the grid's horizon, not on the stations' own reads.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "centralised/ipopt_solver.hpp"
#include "protocol/signal_record.hpp"
#include "signal_file/signal_file.hpp"
#include "support/in_process_fleet.hpp"
#include "support/openadr_events.hpp"

namespace pevsched::in_process_test {
namespace {

using nlohmann::json;

// The signal file as pev-signals writes it after a good poll, fetched now.
void WriteSignal(const fs::path& path, const std::vector<json>& events) {
  SignalFile f;
  f.program = "feeder";
  f.program_id = "p1";
  f.fetched_unix_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  f.events = events;
  f.polls_ok = 1;
  WriteSignalFile(path.string(), f);
}

// 8 stations on the grid signal's price; horizon 64 starts at 16:00 local, 14:00Z.
std::vector<std::string> Signalled(const fs::path& signal) {
  return SmallFleet(60, {"grid.signals=openadr3", "openadr.url=http://127.0.0.1:1/v", "openadr.program=feeder",
                         "openadr.client_id=c", "openadr.client_secret=s", "openadr.signal_file=" + signal.string(),
                         "openadr.default_cap_kw=60", "openadr.safe_cap_kw=15", "openadr.stale_after_s=86400",
                         "station.tariff=grid_signal"});
}

// The grid read version A (a 20 kW cut for an hour, a cheap price for four), the stations read
// version B (no cut then, a 40 kW cut later, a dear price for two hours).
struct TwoReads {
  FleetProcess grid, station;
};
TwoReads LoadTwoReads(const fs::path& dir) {
  const fs::path signal = dir / "signal.json";
  WriteSignal(signal, {test::CapEvent("cutA", "2023-06-05T14:00:00Z", "PT1H", {20}),
                       test::PriceEvent("priceA", "2023-06-05T14:00:00Z", "PT4H", 0.05)});
  TwoReads r;
  r.grid = LoadFleet(Signalled(signal), dir / "state");
  WriteSignal(signal, {test::CapEvent("cutB", "2023-06-05T16:00:00Z", "PT1H", {40}),
                       test::PriceEvent("priceB", "2023-06-05T15:00:00Z", "PT2H", 0.40)});
  r.station = LoadFleet(Signalled(signal), dir / "state");
  return r;
}

// Station i's price term of horizon h.
const Eigen::VectorXd& PriceOf(const FleetHorizon& h, int i) {
  return std::get<PevStationCost>(h.problem.costs[i]).price_per_kwh;
}

// The grid's announcement of its horizon, as grid_phases builds it.
pev::horizon_t AnnouncementOf(const FleetHorizon& h) {
  pev::horizon_t a{};
  a.slots = h.problem.slots;
  EXPECT_TRUE(SetSignalRecord({h.signal_stale, h.cap_source, h.cap_event, h.price_event, h.signal_cap_kw,
                               h.signal_price},
                              &a));
  return a;
}

TEST(AnnouncedSignal, AStationAdoptsTheGridsSignalAndThenPricesAsTheGridDoes) {
  const fs::path dir = Scratch("announced_signal_unit");
  TwoReads r = LoadTwoReads(dir);
  const FleetHorizon& g = r.grid.horizon;
  const int n = g.stations, T = g.problem.slots;
  ASSERT_EQ(r.station.horizon.config_hash, g.config_hash);  // the same config: only the file moved
  // The two reads differ: in the cap record and in every station's price (not a vacuous check).
  ASSERT_NE(r.station.horizon.cap_event, g.cap_event);
  for (int i = 0; i < n; ++i) ASSERT_GT((PriceOf(r.station.horizon, i) - PriceOf(g, i)).cwiseAbs().maxCoeff(), 0.1);

  // By hand, slot 64 = 14:00Z: the caps differ in 64..67 (cutA, 20 against the default 60) and
  // 72..75 (cutB); the prices in 64..79 (priceA against none, priceB, priceB, none): 16 slots.
  EXPECT_EQ(AdoptAnnouncedSignal(AnnouncementOf(g), &r.station), 16);
  const FleetHorizon& s = r.station.horizon;
  EXPECT_EQ(s.config_hash, g.config_hash);
  EXPECT_EQ(s.cap_source, g.cap_source);
  EXPECT_EQ(s.cap_event, g.cap_event);
  EXPECT_EQ(s.price_event, g.price_event);
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < T; ++t) EXPECT_EQ(PriceOf(s, i)[t], PriceOf(g, i)[t]) << "station " << i << " slot " << t;
  for (int t = 0; t < T; ++t) EXPECT_EQ(s.problem.b[t], g.problem.b[t]) << "slot " << t;
  EXPECT_EQ(PriceOf(s, 0)[0], 0.05);  // priceA itself, not a tariff
  EXPECT_EQ(AdoptAnnouncedSignal(AnnouncementOf(g), &r.station), 0);  // now they agree

  // With grid.signals: file the announcement carries no signal: nothing to adopt.
  pev::horizon_t file{};
  file.slots = T;
  ASSERT_TRUE(SetSignalRecord({}, &file));
  EXPECT_EQ(AdoptAnnouncedSignal(file, &r.grid), 0);
}

TEST(AnnouncedSignal, AFileChangedBetweenTheGridsReadAndTheStationsGivesTheGridsPlanEverywhere) {
  const fs::path dir = Scratch("announced_signal_fleet");
  const TwoReads reads = LoadTwoReads(dir);
  const FleetHorizon& g = reads.grid.horizon;
  const int n = g.stations, T = g.problem.slots;
  RunOptions o;
  o.tweak = [&](std::vector<FleetProcess>& copies) {
    for (int i = 0; i < n; ++i) copies[i] = reads.station;  // every station read version B
  };
  const FleetRun r = RunFleet(reads.grid, dir / "out", dir / "state", o);
  ASSERT_TRUE(r.errors.empty()) << Describe(r);
  ASSERT_EQ(r.grid.exit, ServiceExit::kOk) << Describe(r);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(r.stations[i].exit, ServiceExit::kOk) << "station " << i;
    EXPECT_EQ(r.stations[i].stats["signal_adopted_slots"].get<int>(), 16) << "station " << i;
  }

  // Every station's result is the simulator's on the grid's horizon, to the bit; on the
  // stations' own reads it would differ (checked, so the equality says something).
  const Simulated on_grid = Simulate(g), on_own = Simulate(reads.station.horizon);
  int64_t differ = 0, own_differ = 0;
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < T; ++t) {
      differ += r.stations[i].negotiation.x[t] != on_grid.summary.x(i, t);
      own_differ += on_own.summary.x(i, t) != on_grid.summary.x(i, t);
    }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(own_differ, 0);
  ASSERT_TRUE(r.grid.plan.committed) << r.grid.plan.reason;
  EXPECT_LE(BalanceOf(g, r.grid.plan.x), 1e-12);

  // pev-benchmark rebuilt the problem from the stations' published problems: the grid's.
  const CentralisedSolution opt = SolveCentralised(g.problem, IpoptOptions{});
  const CentralisedSolution own = SolveCentralised(reads.station.horizon.problem, IpoptOptions{});
  ASSERT_TRUE(opt.ok() && own.ok());
  EXPECT_NEAR(r.benchmark.f_star, opt.f_star, 1e-9 * std::fabs(opt.f_star));
  EXPECT_GT(std::fabs(own.f_star - opt.f_star), 1e-3 * std::fabs(opt.f_star));
}

}  // namespace
}  // namespace pevsched::in_process_test
