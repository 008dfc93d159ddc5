// LeanFilter against its rule, written out independently here: per-iteration traffic
// (gradient_t, flux_t) of iteration k is kept iff k % K == 0 or k is among the last `tail`
// iterations of its horizon; everything else is kept; the order is the arrival order.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "logger/lean_filter.hpp"
#include "protocol/codec.hpp"
#include "transport/messages.hpp"

namespace pevsched::logger {
namespace {

using namespace pevsched::testing;

struct Sent {
  Item item;
  bool per_iteration;
  int32_t iteration;
};

Item ItemOf(const std::string& channel, std::vector<uint8_t> data, int64_t utime) {
  return Item{channel, utime, std::move(data)};
}

// A horizon as a fleet sends it: announcement and problems, then per iteration three
// gradients and a flux, allocations and a plan at the end.
std::vector<Sent> AHorizon(int iterations, int64_t horizon = kHorizon) {
  std::vector<Sent> s;
  int64_t t = 0;
  auto add = [&](const std::string& ch, std::vector<uint8_t> d, bool per_it, int32_t k) {
    s.push_back({ItemOf(ch, std::move(d), t++), per_it, k});
  };
  pev::horizon_t h = MakeHorizon();
  h.header.horizon_id = horizon;
  add("PEV_HORIZON", Encode(h), false, 0);
  pev::agent_problem_t p = MakeAgentProblem();
  p.header.horizon_id = horizon;
  add("PEV_PROBLEM", Encode(p), false, 0);
  for (int k = 0; k < iterations; ++k) {
    for (int sender = 0; sender < 3; ++sender) {
      pev::gradient_t g = MakeGradient(sender, k, k);
      g.header.horizon_id = horizon;
      add("PEV_GRADIENT", Encode(g), true, k);
    }
    pev::flux_t f = MakeFlux();
    f.header.iteration = k;
    f.header.horizon_id = horizon;
    add("PEV_FLUX", Encode(f), true, k);
  }
  add("PEV_ALLOCATION", Encode(MakeAllocation()), false, 0);
  pev::plan_t plan = MakePlan();
  plan.header.horizon_id = horizon;
  add("PEV_PLAN", Encode(plan), false, 0);
  return s;
}

std::vector<Item> RunFilter(const std::vector<Sent>& sent, const LeanOptions& o, LeanFilter* f = nullptr) {
  LeanFilter local(o);
  LeanFilter& filter = f ? *f : local;
  std::vector<Item> out;
  for (const Sent& s : sent) filter.Offer(s.item, &out);
  filter.Finish(&out);
  return out;
}

std::vector<int64_t> Times(const std::vector<Item>& items) {
  std::vector<int64_t> t;
  for (const Item& i : items) t.push_back(i.utime);
  return t;
}

TEST(LeanFilter, KeepsEveryKthAndTheLastIterationsInOrder) {
  constexpr int kIterations = 47, kEvery = 10, kTail = 3;
  const auto sent = AHorizon(kIterations);
  LeanFilter filter(LeanOptions{kEvery, kTail});
  const auto out = RunFilter(sent, LeanOptions{kEvery, kTail}, &filter);
  std::vector<int64_t> want;
  int64_t dropped = 0;
  for (const Sent& s : sent) {
    const bool keep = !s.per_iteration || s.iteration % kEvery == 0 || s.iteration >= kIterations - kTail;
    if (keep) want.push_back(s.item.utime);
    else ++dropped;
  }
  EXPECT_EQ(Times(out), want);
  EXPECT_EQ(filter.dropped(), dropped);
  EXPECT_EQ(filter.forced(), 0);
  // 0, 10, 20, 30, 40 and 44, 45, 46: 8 iterations of 4 messages, plus 4 others.
  EXPECT_EQ(out.size(), 8u * 4 + 4);
  for (size_t i = 0; i < out.size(); ++i) {
    const Sent& s = sent[static_cast<size_t>(out[i].utime)];
    EXPECT_EQ(out[i].channel, s.item.channel);
    EXPECT_TRUE(out[i].data == s.item.data);
  }
}

TEST(LeanFilter, EveryOneKeepsAll) {
  const auto sent = AHorizon(12);
  EXPECT_EQ(RunFilter(sent, LeanOptions{1, 1}).size(), sent.size());
}

TEST(LeanFilter, TheTailIsPerHorizon) {
  // Horizon A runs to 30 iterations, then horizon B starts: A's last iterations stay.
  auto sent = AHorizon(30, 100);
  auto b = AHorizon(30, 101);
  for (auto& s : b) {
    s.item.utime += static_cast<int64_t>(sent.size());
    sent.push_back(std::move(s));
  }
  const auto out = RunFilter(sent, LeanOptions{20, 2});
  // Per horizon: iterations 0, 20, 28, 29 (4 messages each) and 4 others.
  EXPECT_EQ(out.size(), 2u * (4 * 4 + 4));
}

TEST(LeanFilter, ALateRepeatOfAnUnsampledIterationIsDropped) {
  auto sent = AHorizon(40);
  pev::gradient_t late = MakeGradient(1, 7, 7);  // a repeat of iteration 7, heard at the end
  sent.insert(sent.end() - 2, {ItemOf("PEV_GRADIENT", Encode(late), 9999), true, 7});
  const auto out = RunFilter(sent, LeanOptions{10, 3});
  for (const Item& i : out) EXPECT_NE(i.utime, 9999);
}

TEST(LeanFilter, AtTheEndALateOlderIterationBehindTheLastIsDropped) {
  // Sender 1 lags: its gradient(7) arrives after sender 0's gradient(9), behind messages still
  // among the last two iterations when the recording ends.
  std::vector<Sent> sent;
  for (int k = 0; k < 10; ++k) sent.push_back({ItemOf("PEV_GRADIENT", Encode(MakeGradient(0, k, k)), k), true, k});
  sent.push_back({ItemOf("PEV_GRADIENT", Encode(MakeGradient(1, 7, 7)), 100), true, 7});
  sent.push_back({ItemOf("PEV_GRADIENT", Encode(MakeGradient(1, 9, 9)), 101), true, 9});
  const auto out = RunFilter(sent, LeanOptions{100, 2});
  EXPECT_EQ(Times(out), (std::vector<int64_t>{0, 8, 9, 101}));
}

TEST(LeanFilter, PastTheMemoryBoundItWritesRatherThanDrops) {
  const auto sent = AHorizon(40);
  LeanFilter filter(LeanOptions{10, 40, 1});  // the whole run is "the last 40", held in 1 byte
  const auto out = RunFilter(sent, LeanOptions{10, 40, 1}, &filter);
  EXPECT_EQ(out.size(), sent.size());
  EXPECT_EQ(Times(out), Times([&] {
              std::vector<Item> v;
              for (const Sent& s : sent) v.push_back(s.item);
              return v;
            }()));
  EXPECT_GT(filter.forced(), 0);
  EXPECT_EQ(filter.dropped(), 0);
}

}  // namespace
}  // namespace pevsched::logger
