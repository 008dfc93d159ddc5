#include "core/problem/hard_limits.hpp"

#include <algorithm>
#include <cmath>

namespace pevsched {

HardLimitsReport ProjectOntoHardLimits(const Problem& p, int grid, AgentMatrix* x) {
  const int n = p.agents(), T = p.slots;
  const AgentMatrix before = *x;
  for (int i = 0; i < n; ++i) {
    const auto* c = std::get_if<PevStationCost>(&p.costs[i]);
    if (c == nullptr || i == grid) continue;
    double* xi = x->row(i).data();
    for (int t = 0; t < T; ++t) {
      const EnergyTarget* target = c->TargetAt(t);
      const double limit = target ? target->p_max_kw : 0.0;
      xi[t] = p.IsActive(i, t) ? std::clamp(xi[t], 0.0, std::max(limit, 0.0)) : 0.0;
    }
    for (const EnergyTarget& target : c->targets) {
      const double planned = target.energy_kwh - c->Shortfall(target, xi, p.ActiveRow(i));
      const double need = target.energy_kwh + target.surplus_kwh;
      if (planned <= need || planned <= 0.0) continue;
      const double scale = std::max(need, 0.0) / planned;
      for (int t = target.from_slot; t < target.to_slot; ++t) xi[t] *= scale;
    }
  }
  const auto* g = std::get_if<GridAgentCost>(&p.costs[grid]);
  const bool capped = g != nullptr && g->mode == GridMode::kCapacity;
  for (int t = 0; t < T; ++t) {
    double load = 0.0;
    for (int i = 0; i < n; ++i)
      if (i != grid && p.IsActive(i, t)) load += p.a[i] * (*x)(i, t);
    if (capped && load > p.b[t]) {
      const double scale = p.b[t] > 0.0 ? p.b[t] / load : 0.0;
      load = 0.0;
      for (int i = 0; i < n; ++i) {
        if (i == grid || !p.IsActive(i, t)) continue;
        (*x)(i, t) *= scale;
        load += p.a[i] * (*x)(i, t);
      }
    }
    (*x)(grid, t) = (p.b[t] - load) / p.a[grid];
  }
  HardLimitsReport report;
  for (int i = 0; i < n; ++i) {
    if (i == grid) continue;
    for (int t = 0; t < T; ++t) {
      const double d = std::fabs((*x)(i, t) - before(i, t));
      report.moved_kw = std::max(report.moved_kw, d);
      report.moved_total_kw += d;
    }
  }
  return report;
}

}  // namespace pevsched
