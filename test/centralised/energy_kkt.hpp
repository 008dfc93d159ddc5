#pragma once
// KKT at a candidate optimum, with the exact kink of the firm energy targets: in every slot each
// active agent's gradient equals a_i*lambda(t), where a target's slope in its shortfall e is
// u'(e) = v*sgn(e) + 2we off the kink and may be anything in [-v, v] at e = 0 (plus 2we = 0).
// Computed from CostGradient with zero multipliers and weight (its energy slope is then exactly
// 2we, added back here), so the slope each slot implies is recovered independently of how the
// code picks a subgradient at the kink.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/problem/problem.hpp"

namespace pevsched::testing {

struct EnergyKktCounts {
  int kinked = 0;     // targets met exactly (e = 0)
  int short_of = 0;   // targets left short (e > 0)
};

inline EnergyKktCounts ExpectEnergyKkt(const Problem& p, const AgentMatrix& x, const Eigen::VectorXd& lambda,
                                       double tol, double kink_tol = 1e-6) {
  EnergyKktCounts counts;
  for (int i = 0; i < p.agents(); ++i) {
    const double* xi = x.row(i).data();
    std::vector<double> cancel, g(p.slots);
    const auto* c = std::get_if<PevStationCost>(&p.costs[i]);
    if (c) cancel.assign(c->targets.size(), 0.0);
    CostGradient(p.costs[i], xi, p.ActiveRow(i), p.slots, g.data(), cancel.empty() ? nullptr : cancel.data(), 0.0);
    std::vector<char> in_target(p.slots, 0);
    if (c) {
      for (const EnergyTarget& target : c->targets) {
        const double e = c->Shortfall(target, xi, p.ActiveRow(i));
        double lo = 1e300, hi = -1e300;
        for (int t = target.from_slot; t < target.to_slot; ++t) {
          in_target[t] = 1;
          if (!p.IsActive(i, t)) continue;
          const double slope = (g[t] - p.a[i] * lambda[t]) / (c->eta * c->slot_h) + 2.0 * c->energy_weight * e;
          lo = std::min(lo, slope);
          hi = std::max(hi, slope);
        }
        if (lo > hi) continue;
        const double scale = std::max(1.0, target.value_per_kwh);
        EXPECT_LE(hi - lo, tol * scale) << "one energy slope per target: agent " << i;
        if (std::abs(e) <= kink_tol) {
          ++counts.kinked;
          EXPECT_LE(std::max(std::abs(lo), std::abs(hi)), target.value_per_kwh + tol * scale)
              << "slope outside [-v, v] at the kink: agent " << i;
        } else {
          counts.short_of += e > 0;
          const double u_slope = (e > 0 ? target.value_per_kwh : -target.value_per_kwh) + 2.0 * c->energy_weight * e;
          EXPECT_NEAR(lo, u_slope, tol * scale) << "agent " << i << " e " << e;
        }
      }
    }
    for (int t = 0; t < p.slots; ++t)
      if (p.IsActive(i, t) && !in_target[t]) {
        EXPECT_NEAR(g[t], p.a[i] * lambda[t], tol * std::max(1.0, std::abs(lambda[t]))) << "agent " << i << " slot " << t;
      }
  }
  return counts;
}

}  // namespace pevsched::testing
