#include "core/problem/energy_multipliers.hpp"

#include <algorithm>
#include <cmath>

namespace pevsched {
namespace {

inline bool On(const unsigned char* active, int t) { return active == nullptr || active[t] != 0; }

void UpdateStation(const PevStationCost& c, const double* x, const unsigned char* active, int slots, double weight,
                   double* mu) {
  for (size_t j = 0; j < c.targets.size(); ++j) {
    const EnergyTarget& target = c.targets[j];
    const double e = c.Shortfall(target, x, active);
    mu[j] = std::clamp(mu[j] + 2.0 * weight * e, -target.value_per_kwh, target.value_per_kwh);
  }
  if (c.penalty.kind != PenaltyKind::kExact) return;
  double* upper = mu + c.targets.size();  // x - p_max <= 0
  double* lower = upper + slots;          // -x <= 0
  for (const EnergyTarget& target : c.targets)
    for (int t = target.from_slot; t < target.to_slot; ++t) {
      if (!On(active, t)) continue;
      upper[t] = c.penalty.ShiftedDerivative(x[t] - target.p_max_kw, upper[t]);
      lower[t] = c.penalty.ShiftedDerivative(-x[t], lower[t]);
    }
}

void UpdateGridCap(const GridAgentCost& g, const double* s, const unsigned char* active, int slots, double* mu) {
  if (g.mode != GridMode::kCapacity || !g.exact_cap) return;
  const Penalty cap{PenaltyKind::kSquaredHinge, g.sigma_g};
  for (int t = 0; t < slots; ++t)
    if (On(active, t)) mu[t] = cap.ShiftedDerivative(g.CapFloorKw(t) - s[t], mu[t]);  // floor - s <= 0
}

}  // namespace

EnergyMultipliers ZeroEnergyMultipliers(const Problem& problem) {
  EnergyMultipliers mu(problem.agents());
  for (int i = 0; i < problem.agents(); ++i) mu[i].assign(MultiplierCount(problem.costs[i], problem.slots), 0.0);
  return mu;
}

EnergyMultipliers StartMultipliers(const Problem& problem, const EnergyMultipliers* start) {
  return start && !start->empty() ? *start : ZeroEnergyMultipliers(problem);
}

bool MultipliersFit(const Problem& problem, const EnergyMultipliers& mu, std::string* error) {
  if (mu.empty()) return true;
  auto fail = [&](int i, const std::string& why) {
    if (error) *error = "start multipliers of agent " + std::to_string(i) + ": " + why;
    return false;
  };
  if (static_cast<int>(mu.size()) != problem.agents()) return fail(0, "one row per agent expected");
  for (int i = 0; i < problem.agents(); ++i) {
    const AgentCost& cost = problem.costs[i];
    if (static_cast<int>(mu[i].size()) != MultiplierCount(cost, problem.slots)) return fail(i, "wrong count");
    const int targets = EnergyTargetCount(cost);
    for (size_t m = 0; m < mu[i].size(); ++m) {
      if (!std::isfinite(mu[i][m])) return fail(i, "not finite");
      if (static_cast<int>(m) >= targets) {
        if (mu[i][m] < 0.0) return fail(i, "a limit's multiplier below 0");
        continue;
      }
      const double v = std::get<PevStationCost>(cost).targets[m].value_per_kwh;
      if (std::abs(mu[i][m]) > v) return fail(i, "a target's multiplier outside [-v, v]");
    }
  }
  return true;
}

void UpdateEnergyMultipliers(const AgentCost& cost, const double* x, const unsigned char* active, int slots,
                             double weight, double* mu) {
  if (const auto* c = std::get_if<PevStationCost>(&cost)) UpdateStation(*c, x, active, slots, weight, mu);
  if (const auto* g = std::get_if<GridAgentCost>(&cost)) UpdateGridCap(*g, x, active, slots, mu);
}

void UpdateEnergyMultipliers(const Problem& problem, const AgentMatrix& x, double weight, EnergyMultipliers* mu) {
  for (int i = 0; i < problem.agents(); ++i)
    if (!(*mu)[i].empty())
      UpdateEnergyMultipliers(problem.costs[i], x.row(i).data(), problem.ActiveRow(i), problem.slots, weight,
                              (*mu)[i].data());
}

}  // namespace pevsched
