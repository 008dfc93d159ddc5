// The QP reformulation is exact: at the optimal epigraph values its objective is TotalCost.
#include "centralised/qp_model.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "centralised/instances.hpp"

namespace pevsched {
namespace {

using testing::PaperInstance;
using testing::PaperSpec;
using testing::PevInstance;
using testing::PevSpec;

// x spread well beyond every box and energy target, so every penalty branch is exercised.
AgentMatrix RandomX(const Problem& p, unsigned seed, double lo, double hi) {
  std::mt19937_64 rng(seed);
  AgentMatrix x = AgentMatrix::Zero(p.agents(), p.slots);
  for (int i = 0; i < p.agents(); ++i)
    for (int t = 0; t < p.slots; ++t)
      if (p.IsActive(i, t)) x(i, t) = testing::Uniform(rng, lo, hi);
  return x;
}

void ExpectExact(const Problem& p, const AgentMatrix& x) {
  QpModel m;
  std::string error;
  ASSERT_TRUE(BuildQpModel(p, &m, &error)) << error;
  const Eigen::VectorXd y = LiftToQp(m, x);
  const double f = TotalCost(p, x);
  EXPECT_NEAR(QpObjective(m, y), f, 1e-12 * std::max(1.0, std::abs(f)));
  EXPECT_DOUBLE_EQ(OriginalObjective(p, m, y), f);
  EXPECT_EQ(ExtractAgentMatrix(m, y), x);
  // Every epigraph row holds, and each epigraph is as small as it may be (tight or at 0).
  const Eigen::VectorXd g = ConstraintValues(m, y);
  for (int k = 0; k < m.num_epigraphs(); ++k) {
    const int r = m.epigraph_row[k];
    EXPECT_GE(g[r], m.row_lower[r] - 1e-9);
    const double v = y[m.triplets[m.row_start[r]].col()];
    EXPECT_GE(v, 0.0);
    if (v > 0.0) {
      EXPECT_NEAR(g[r], m.row_lower[r], 1e-9 * std::max(1.0, std::abs(m.row_lower[r])));
    }
  }
  // Every energy row holds with equality, and p, m are the shortfall's two parts (p*m = 0).
  for (const QpModel::EnergySplit& split : m.energy_splits) {
    EXPECT_NEAR(g[split.row], m.row_lower[split.row], 1e-9 * std::max(1.0, std::abs(m.row_lower[split.row])));
    EXPECT_GE(y[split.plus], 0.0);
    EXPECT_GE(y[split.minus], 0.0);
    EXPECT_EQ(y[split.plus] * y[split.minus], 0.0);
  }
}

TEST(QpModel, ObjectiveEqualsTotalCostForPaperHinge) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Problem p = PaperInstance(seed, PaperSpec{.slots = 3, .random_a = true});
    ExpectExact(p, RandomX(p, 100 + seed, -50.0, 200.0));
  }
}

TEST(QpModel, ObjectiveEqualsTotalCostForPaperSquaredHingeWithMask) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Problem p = PaperInstance(seed, PaperSpec{.slots = 4,
                                                    .penalty = PenaltyKind::kSquaredHinge,
                                                    .penalty_weight = 3.0,
                                                    .participation = 0.6});
    ExpectExact(p, RandomX(p, 200 + seed, -50.0, 200.0));
  }
}

TEST(QpModel, ObjectiveEqualsTotalCostForPevHorizons) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    for (GridMode mode : {GridMode::kCapacity, GridMode::kTracking}) {
      for (PenaltyKind kind : {PenaltyKind::kSquaredHinge, PenaltyKind::kHinge}) {
        const Problem p = PevInstance(seed, PevSpec{.grid_mode = mode, .penalty = kind});
        // Small x leaves energy unmet, large x overshoots p_max; negative x hits h(-x) and h(-s).
        ExpectExact(p, RandomX(p, 300 + seed, -10.0, 10.0));
        ExpectExact(p, RandomX(p, 400 + seed, -30.0, 40.0));
      }
    }
  }
}

// A free surplus (a day's session still plugged in after the day) is exact too: no cost while
// the delivery lies within [E - S, E], u of the distance outside it.
TEST(QpModel, ObjectiveEqualsTotalCostWithAFreeSurplus) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Problem p = PevInstance(seed, PevSpec{});
    for (auto& cost : p.costs)
      if (auto* c = std::get_if<PevStationCost>(&cost))
        for (EnergyTarget& target : c->targets) target.surplus_kwh = 0.5 * target.energy_kwh;
    ExpectExact(p, RandomX(p, 500 + seed, -10.0, 10.0));
    ExpectExact(p, RandomX(p, 600 + seed, 0.0, 40.0));
    // And the dead zone costs nothing: the cost with S equals the cost without any target at a
    // delivery inside [E - S, E] (checked by hand on station 0's first target).
    auto& c = std::get<PevStationCost>(p.costs[0]);
    const EnergyTarget& t = c.targets[0];
    EXPECT_EQ(t.Excess(-0.25 * t.energy_kwh), 0.0);
    EXPECT_DOUBLE_EQ(t.Excess(-0.75 * t.energy_kwh), -0.25 * t.energy_kwh);
    EXPECT_DOUBLE_EQ(t.Excess(0.1), 0.1);
  }
}

TEST(QpModel, CountsVariablesRowsAndEmptySlots) {
  Problem p = PaperInstance(7, PaperSpec{.agents = 3, .slots = 4});
  p.active = {1, 0, 1, 0,  //
              1, 0, 0, 0,  //
              0, 0, 1, 0};
  p.b << 10.0, 0.0, 20.0, 0.0;
  QpModel m;
  std::string error;
  ASSERT_TRUE(BuildQpModel(p, &m, &error)) << error;
  EXPECT_EQ(m.num_x, 4);
  EXPECT_EQ(m.num_epigraphs(), 8);  // two hinges per active (i,t)
  EXPECT_EQ(m.num_vars(), 12);
  EXPECT_EQ(m.num_rows(), 2 + 8);   // coupling rows for slots 0 and 2 only
  EXPECT_EQ(m.empty_slots, (std::vector<int>{1, 3}));
  EXPECT_EQ(m.coupling_row, (std::vector<int>{0, -1, 1, -1}));
  EXPECT_EQ(m.XIndex(0, 1), -1);
  EXPECT_EQ(m.XIndex(2, 2), 3);
  EXPECT_EQ(m.row_start.size(), static_cast<size_t>(m.num_rows() + 1));
  EXPECT_EQ(m.row_start.back(), static_cast<int>(m.triplets.size()));
}

TEST(QpModel, EnergyTargetWithNoActiveSlotIsAConstant) {
  Problem p = PevInstance(3, PevSpec{.stations = 1, .slots = 4});
  auto& station = std::get<PevStationCost>(p.costs[0]);
  station.targets = {EnergyTarget{0, 2, 6.0, 11.0, 1.25}, EnergyTarget{2, 4, 3.0, 7.4, 1.0}};
  p.active = {0, 0, 1, 1, 1, 1, 1, 1};  // the first session's slots are all masked out
  QpModel m;
  std::string error;
  ASSERT_TRUE(BuildQpModel(p, &m, &error)) << error;
  EXPECT_DOUBLE_EQ(m.constant, 1.25 * 6.0 + station.energy_weight * 36.0);
  EXPECT_EQ(m.energy_splits.size(), 1u);
  ExpectExact(p, RandomX(p, 9, -5.0, 25.0));
}

TEST(QpModel, RejectsInvalidAndNonConvexProblems) {
  QpModel m;
  std::string error;
  Problem p = PaperInstance(1, PaperSpec{.agents = 3});
  p.a[1] = 0.0;
  EXPECT_FALSE(BuildQpModel(p, &m, &error));
  EXPECT_FALSE(error.empty());
  p = PaperInstance(1, PaperSpec{.agents = 3, .penalty_weight = -1.0});
  error.clear();
  EXPECT_FALSE(BuildQpModel(p, &m, &error));
  EXPECT_NE(error.find("penalty"), std::string::npos) << error;
}

}  // namespace
}  // namespace pevsched
