// The commit projection onto the hard limits, on random PEV horizons with plans that break
// every limit: the result keeps the balance, the cap, every EV's box and every session's need,
// and a plan already inside the limits is left alone.
#include <gtest/gtest.h>

#include <random>

#include "centralised/instances.hpp"
#include "core/problem/hard_limits.hpp"

namespace pevsched {
namespace {

using testing::PevInstance;
using testing::PevSpec;

// A balanced plan far outside the limits: x in [-5, 30] kW, s = P - sum x.
AgentMatrix WildPlan(const Problem& p, unsigned seed) {
  std::mt19937_64 rng(seed);
  const int n = p.agents() - 1;
  AgentMatrix x = AgentMatrix::Zero(p.agents(), p.slots);
  for (int t = 0; t < p.slots; ++t) {
    double load = 0.0;
    for (int i = 0; i < n; ++i)
      if (p.IsActive(i, t)) load += p.a[i] * (x(i, t) = testing::Uniform(rng, -5.0, 30.0));
    x(n, t) = p.b[t] - load;
  }
  return x;
}

void ExpectWithinHardLimits(const Problem& p, const AgentMatrix& x) {
  const int n = p.agents() - 1;
  EXPECT_LE(BalanceErrorRel(p, x), 1e-12);
  for (int t = 0; t < p.slots; ++t) {
    double load = 0.0;
    for (int i = 0; i < n; ++i) load += p.IsActive(i, t) ? p.a[i] * x(i, t) : 0.0;
    if (std::get<GridAgentCost>(p.costs[n]).mode == GridMode::kCapacity) {
      EXPECT_LE(load, std::max(p.b[t], 0.0) * (1 + 1e-12) + 1e-12) << "slot " << t;
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto& c = std::get<PevStationCost>(p.costs[i]);
    for (int t = 0; t < p.slots; ++t) {
      const EnergyTarget* target = c.TargetAt(t);
      if (!p.IsActive(i, t) || !target) {
        EXPECT_EQ(x(i, t), 0.0);
        continue;
      }
      EXPECT_GE(x(i, t), 0.0);
      EXPECT_LE(x(i, t), target->p_max_kw);
    }
    for (const EnergyTarget& target : c.targets)
      EXPECT_GE(c.Shortfall(target, x.row(i).data(), p.ActiveRow(i)), -1e-9) << "station " << i;
  }
}

TEST(HardLimits, AWildPlanEndsInsideEveryLimitAndStillBalances) {
  for (GridMode mode : {GridMode::kCapacity, GridMode::kTracking}) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
      SCOPED_TRACE(::testing::Message() << ToString(mode) << " seed " << seed);
      const Problem p = PevInstance(seed, PevSpec{.grid_mode = mode});
      AgentMatrix x = WildPlan(p, 50 + seed);
      ASSERT_LE(BalanceErrorRel(p, x), 1e-12);
      const HardLimitsReport report = ProjectOntoHardLimits(p, p.agents() - 1, &x);
      ExpectWithinHardLimits(p, x);
      EXPECT_GT(report.moved_kw, 0.0);
      EXPECT_GE(report.moved_total_kw, report.moved_kw);
      // Projecting again changes nothing: the result is a fixed point.
      const AgentMatrix once = x;
      const HardLimitsReport again = ProjectOntoHardLimits(p, p.agents() - 1, &x);
      EXPECT_LE(again.moved_kw, 1e-12);
      EXPECT_LE((x - once).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(HardLimits, AnOverCapSlotScalesItsStationsTogetherAndHandsTheExcessToTheGrid) {
  Problem p = PevInstance(2, PevSpec{.stations = 3, .slots = 2, .grid_mode = GridMode::kCapacity});
  for (auto& cost : p.costs)
    if (auto* c = std::get_if<PevStationCost>(&cost)) c->targets = {EnergyTarget{0, 2, 100.0, 11.0, 1.0}};
  p.active.assign(static_cast<size_t>(4) * 2, 1);
  p.a = Eigen::VectorXd::Ones(4);
  p.b << 10.0, -3.0;
  AgentMatrix x(4, 2);
  x << 6.0, 1.0,  //
      4.0, 2.0,   //
      10.0, 3.0,  //
      -10.0, -9.0;
  ProjectOntoHardLimits(p, 3, &x);
  // Slot 0: 20 kW asked, 10 kW allowed: each station gets half. Slot 1: P < 0, nobody charges.
  EXPECT_DOUBLE_EQ(x(0, 0), 3.0);
  EXPECT_DOUBLE_EQ(x(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(x(2, 0), 5.0);
  EXPECT_DOUBLE_EQ(x(3, 0), 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(x(i, 1), 0.0);
  EXPECT_DOUBLE_EQ(x(3, 1), -3.0);
}

TEST(HardLimits, APlanInsideTheLimitsIsLeftAlone) {
  const Problem p = PevInstance(4, PevSpec{.grid_mode = GridMode::kCapacity});
  const int n = p.agents() - 1;
  AgentMatrix x = AgentMatrix::Zero(p.agents(), p.slots);
  for (int t = 0; t < p.slots; ++t) x(n, t) = p.b[t];
  const AgentMatrix before = x;
  const HardLimitsReport report = ProjectOntoHardLimits(p, n, &x);
  EXPECT_EQ(report.moved_kw, 0.0);
  EXPECT_EQ(x, before);
}

}  // namespace
}  // namespace pevsched
