// Receiver checks: header filter, finiteness, duplicates, and the drop counters.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "transport/messages.hpp"
#include "protocol/codec.hpp"
#include "transport/lcm_bus.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Checks, HeaderFilterNamesEachReason) {
  const HeaderFilter f = Filter();
  EXPECT_EQ(CheckHeader(Header(0, 0, 0), f), DropReason::kNone);
  EXPECT_EQ(CheckHeader(Header(5, 3, 0), f), DropReason::kNone);
  EXPECT_EQ(CheckHeader(Header(-2, 0, 0), f), DropReason::kNone);  // the benchmark
  pev::header_t h = Header(1, 0, 0);
  h.fleet_id = kFleet + 1;
  EXPECT_EQ(CheckHeader(h, f), DropReason::kForeignFleet);
  h = Header(1, 0, 0);
  h.horizon_id = kHorizon - 1;
  EXPECT_EQ(CheckHeader(h, f), DropReason::kForeignHorizon);
  EXPECT_EQ(CheckHeader(Header(6, 0, 0), f), DropReason::kUnknownSender);
  EXPECT_EQ(CheckHeader(Header(-1, 0, 0), f), DropReason::kUnknownSender);
  HeaderFilter later = f;
  later.min_iteration = 4;
  EXPECT_EQ(CheckHeader(Header(1, 3, 0), later), DropReason::kStaleIteration);
  EXPECT_EQ(CheckHeader(Header(1, 4, 0), later), DropReason::kNone);
  // Fleet is checked first: a foreign, stale message from an unknown sender is foreign.
  h = Header(99, -5, 0);
  h.fleet_id = 1;
  EXPECT_EQ(CheckHeader(h, later), DropReason::kForeignFleet);
}

TEST(Checks, EveryDoubleOfEveryTypeIsCheckedForFiniteness) {
  EXPECT_TRUE(AllFinite(MakeHorizon()) && AllFinite(MakeAgentProblem()) &&
              AllFinite(MakeGradient()) && AllFinite(MakeFlux()) &&
              AllFinite(MakeAllocation()) && AllFinite(MakePlan()) &&
              AllFinite(MakeBenchmark()));
  auto horizon = MakeHorizon();
  horizon.available_kw[3] = kNaN;
  EXPECT_FALSE(AllFinite(horizon));
  const std::vector<void (*)(pev::agent_problem_t&)> problem_edits = {
      [](auto& m) { m.a = kNaN; }, [](auto& m) { m.x0[1] = kInf; },
      [](auto& m) { m.price_per_kwh[2] = -kInf; }, [](auto& m) { m.slot_h = kNaN; },
      [](auto& m) { m.gamma = kNaN; }, [](auto& m) { m.target_energy_kwh[0] = kNaN; },
      [](auto& m) { m.eta = kNaN; }, [](auto& m) { m.energy_weight = kNaN; },
      [](auto& m) { m.target_p_max_kw[1] = kNaN; }, [](auto& m) { m.penalty_weight = kNaN; },
      [](auto& m) { m.grid_quadratic = kNaN; }, [](auto& m) { m.grid_sigma = kNaN; }};
  for (size_t i = 0; i < problem_edits.size(); ++i) {
    auto m = MakeAgentProblem();
    problem_edits[i](m);
    EXPECT_FALSE(AllFinite(m)) << "agent_problem_t edit " << i;
  }
  const std::vector<void (*)(pev::gradient_t&)> gradient_edits = {
      [](auto& m) { m.z[0] = kNaN; }, [](auto& m) { m.x[2] = kInf; },
      [](auto& m) { m.f = kNaN; }, [](auto& m) { m.spread_hi[1] = kNaN; },
      [](auto& m) { m.spread_lo[1] = -kInf; }, [](auto& m) { m.echo_applied[1][2] = kNaN; }};
  for (size_t i = 0; i < gradient_edits.size(); ++i) {
    auto m = MakeGradient();
    gradient_edits[i](m);
    EXPECT_FALSE(AllFinite(m)) << "gradient_t edit " << i;
  }
  auto flux = MakeFlux();
  flux.cumulative[2][1] = kNaN;
  EXPECT_FALSE(AllFinite(flux));
  flux = MakeFlux();
  flux.last[0][0] = kInf;
  EXPECT_FALSE(AllFinite(flux));
  const std::vector<void (*)(pev::allocation_t&)> allocation_edits = {
      [](auto& m) { m.x[1] = kNaN; }, [](auto& m) { m.f = kInf; },
      [](auto& m) { m.applied[1][0] = kNaN; }};
  for (auto edit : allocation_edits) {
    auto m = MakeAllocation();
    edit(m);
    EXPECT_FALSE(AllFinite(m));
  }
  const std::vector<void (*)(pev::plan_t&)> plan_edits = {
      [](auto& m) { m.x[2][1] = kNaN; }, [](auto& m) { m.s[0] = kInf; },
      [](auto& m) { m.balance_error_rel = kNaN; }};
  for (auto edit : plan_edits) {
    auto m = MakePlan();
    edit(m);
    EXPECT_FALSE(AllFinite(m));
  }
  const std::vector<void (*)(pev::benchmark_t&)> benchmark_edits = {
      [](auto& m) { m.f_star = kNaN; }, [](auto& m) { m.x_star[0][1] = kInf; },
      [](auto& m) { m.lambda_star[1] = kNaN; }, [](auto& m) { m.solve_s = kNaN; }};
  for (auto edit : benchmark_edits) {
    auto m = MakeBenchmark();
    edit(m);
    EXPECT_FALSE(AllFinite(m));
  }
}

// What a service does with each message: Screen, then the duplicate check, counting drops.
TEST(Checks, ScreeningOverMemqCountsEveryReason) {
  LcmBus bus("memq://");
  ASSERT_TRUE(bus.good());
  HeaderFilter filter = Filter();
  filter.min_iteration = 9;
  DropCounters drops;
  SeqTracker seqs;
  std::vector<int64_t> accepted;
  bus.Subscribe("GRADIENT", [&](const ReceivedMessage& m) {
    pev::gradient_t g;
    DropReason r = Screen(m, filter, &g);
    if (r == DropReason::kNone && !AcceptSeq(seqs, m.channel, g.header)) r = DropReason::kDuplicate;
    drops.Add(r);
    if (r == DropReason::kNone) accepted.push_back(g.header.seq);
  });
  auto send = [&](pev::gradient_t g) { ASSERT_TRUE(PublishMessage(bus, "GRADIENT", g)); };
  send(MakeGradient(1, 9, 0));  // accepted
  send(MakeGradient(1, 9, 1));  // accepted
  send(MakeGradient(1, 9, 1));  // duplicate
  auto g = MakeGradient(1, 9, 2);
  g.header.fleet_id = 8;
  send(g);  // foreign fleet
  g = MakeGradient(1, 9, 3);
  g.header.horizon_id = 41;
  send(g);  // foreign horizon
  send(MakeGradient(17, 9, 0));  // unknown sender
  send(MakeGradient(2, 8, 0));   // stale
  g = MakeGradient(2, 9, 1);
  g.z[1] = kNaN;
  send(g);  // non-finite
  g = MakeGradient(2, 9, 2);
  g.echo_applied[0][0] = kInf;
  send(g);  // non-finite
  const std::vector<uint8_t> junk = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  ASSERT_TRUE(bus.Publish("GRADIENT", junk.data(), junk.size()));  // undecodable
  const auto flux = Encode(MakeFlux());
  ASSERT_TRUE(bus.Publish("GRADIENT", flux.data(), flux.size()));  // wrong type: undecodable
  send(MakeGradient(0, 10, 0));  // accepted
  EXPECT_EQ(bus.Handle(100), 12);

  EXPECT_EQ(accepted, (std::vector<int64_t>{0, 1, 0}));
  EXPECT_EQ(drops.Get(DropReason::kUndecodable), 2);
  EXPECT_EQ(drops.Get(DropReason::kForeignFleet), 1);
  EXPECT_EQ(drops.Get(DropReason::kForeignHorizon), 1);
  EXPECT_EQ(drops.Get(DropReason::kUnknownSender), 1);
  EXPECT_EQ(drops.Get(DropReason::kStaleIteration), 1);
  EXPECT_EQ(drops.Get(DropReason::kNonFinite), 2);
  EXPECT_EQ(drops.Get(DropReason::kDuplicate), 1);
  EXPECT_EQ(drops.total(), 9);
  const auto map = drops.ToMap();
  EXPECT_EQ(map.size(), static_cast<size_t>(DropReason::kCount) - 1);  // every reason but kNone
  EXPECT_EQ(drops.ToMap(true).size(), 7u);                            // those that occurred
  EXPECT_EQ(map.at("own_message"), 0);
  EXPECT_EQ(map.at("undecodable"), 2);
  EXPECT_EQ(map.at("foreign_fleet"), 1);
  EXPECT_EQ(map.at("foreign_horizon"), 1);
  EXPECT_EQ(map.at("unknown_sender"), 1);
  EXPECT_EQ(map.at("stale_iteration"), 1);
  EXPECT_EQ(map.at("non_finite"), 2);
  EXPECT_EQ(map.at("duplicate"), 1);
  DropCounters sum;
  sum += drops;
  sum += drops;
  EXPECT_EQ(sum.total(), 18);
  EXPECT_EQ(sum.Get(DropReason::kNonFinite), 4);
  EXPECT_EQ(ToString(DropReason::kStaleIteration), "stale_iteration");
}

TEST(Checks, SeqTrackerAcceptsReorderingAndRejectsRepeats) {
  SeqTracker t;
  auto h = [](int32_t sender, int64_t seq) { return Header(sender, 0, seq); };
  EXPECT_TRUE(AcceptSeq(t, "A", h(1, 0)));
  EXPECT_TRUE(AcceptSeq(t, "A", h(1, 2)));
  EXPECT_EQ(t.missing(), 1);  // seq 1 not yet seen
  EXPECT_TRUE(AcceptSeq(t, "A", h(1, 1)));  // late, but new
  EXPECT_EQ(t.missing(), 0);
  EXPECT_FALSE(AcceptSeq(t, "A", h(1, 1)));
  EXPECT_FALSE(AcceptSeq(t, "A", h(1, 2)));
  EXPECT_TRUE(AcceptSeq(t, "A", h(2, 1)));  // another sender has its own sequence
  EXPECT_TRUE(AcceptSeq(t, "B", h(1, 1)));  // and so has another channel
  EXPECT_TRUE(AcceptSeq(t, "A", h(1, 100)));
  EXPECT_FALSE(AcceptSeq(t, "A", h(1, 30)));  // older than the 64-message window
  EXPECT_TRUE(AcceptSeq(t, "A", h(1, 40)));
  EXPECT_FALSE(AcceptSeq(t, "A", h(1, -1)));
  EXPECT_EQ(t.missing(), (100 + 1 - 5) + 1 + 1);  // A/1: 96 gaps; A/2 and B/1: seq 0
}

// An independent reference: Python's codec would do, but the rules are short enough to list.
TEST(Checks, Utf8ValidAcceptsUtf8AndRejectsEverythingElse) {
  for (const std::string ok : {"", "iteration_budget", "gr\xC3\xBCn", "\xE2\x82\xAC 0.25/kWh",
                               "\xF0\x9F\x94\x8B", "\xF4\x8F\xBF\xBF"})
    EXPECT_TRUE(Utf8Valid(ok)) << ok;
  for (const std::string bad : {"\xFF", "\xC3", "ab\xE2\x82", "\xC0\xAF" /* overlong '/' */,
                                "\xE0\x80\xAF", "\xED\xA0\x80" /* surrogate */, "\xF4\x90\x80\x80" /* > U+10FFFF */,
                                "\x80", "ok\xC3\x28"})
    EXPECT_FALSE(Utf8Valid(bad)) << ::testing::PrintToString(bad);
}

// Each of issue 11's crash inputs is dropped by the screen as out_of_range.
TEST(Checks, ScreenDropsBadTextEnumsAndPowersAsOutOfRange) {
  const HeaderFilter f = Filter();
  auto screen = [&](const auto& msg) {
    std::vector<uint8_t> buf = Encode(msg);
    EXPECT_FALSE(buf.empty());
    ReceivedMessage m{"X", 0, buf.data(), buf.size()};
    std::decay_t<decltype(msg)> out;
    return Screen(m, f, &out);
  };
  pev::gradient_t g = MakeGradient(1, 9, 17);
  EXPECT_EQ(screen(g), DropReason::kNone);
  g.criterion = "\xFF\xFEnot text";
  EXPECT_EQ(screen(g), DropReason::kOutOfRange);
  g = MakeGradient(1, 9, 17);
  g.criterion = std::string(kMaxTextBytes + 1, 'a');
  EXPECT_EQ(screen(g), DropReason::kOutOfRange);
  g = MakeGradient(1, 9, 17);
  g.finished = 7;
  EXPECT_EQ(screen(g), DropReason::kOutOfRange);
  g = MakeGradient(1, 9, 17);
  g.x[0] = 2 * kMaxPowerKw;
  EXPECT_EQ(screen(g), DropReason::kOutOfRange);

  pev::plan_t p = MakePlan();
  p.header = Header(5, 0, 0);
  EXPECT_EQ(screen(p), DropReason::kNone);
  p.reason = "\xC0\xAF";
  EXPECT_EQ(screen(p), DropReason::kOutOfRange);
  p = MakePlan();
  p.header = Header(5, 0, 0);
  p.committed = 11;
  EXPECT_EQ(screen(p), DropReason::kOutOfRange);
  p = MakePlan();
  p.header = Header(5, 0, 0);
  p.x[0][0] = -1e308;
  EXPECT_EQ(screen(p), DropReason::kOutOfRange);

  pev::benchmark_t b = MakeBenchmark();
  b.header = Header(-2, 0, 0);
  EXPECT_EQ(screen(b), DropReason::kNone);
  b.status = "\xE0\x80";
  EXPECT_EQ(screen(b), DropReason::kOutOfRange);
  pev::allocation_t a = MakeAllocation();
  a.header = Header(1, 0, 0);
  EXPECT_EQ(screen(a), DropReason::kNone);
  a.termination = "\x80";
  EXPECT_EQ(screen(a), DropReason::kOutOfRange);
  pev::horizon_t h = MakeHorizon();
  h.header = Header(5, 0, 0);
  EXPECT_EQ(screen(h), DropReason::kNone);
  h.start = 2;
  EXPECT_EQ(screen(h), DropReason::kOutOfRange);
}

// A sender's first seq may be INT64_MAX (the logger counts whatever arrives): the window shift
// and the gap count overflowed int64 (UB). Found by review; the sanitizer build checks it.
TEST(Checks, SeqTrackerSurvivesExtremeSequenceNumbers) {
  SeqTracker t;
  const int64_t max = std::numeric_limits<int64_t>::max();
  EXPECT_TRUE(AcceptSeq(t, "A", Header(1, 0, max)));
  EXPECT_FALSE(AcceptSeq(t, "A", Header(1, 0, max)));
  EXPECT_TRUE(AcceptSeq(t, "B", Header(1, 0, max)));
  EXPECT_EQ(t.missing(), max);  // saturates
}

}  // namespace
}  // namespace pevsched
