#include "core/problem/energy_multipliers.hpp"

#include <algorithm>

namespace pevsched {

EnergyMultipliers ZeroEnergyMultipliers(const Problem& problem) {
  EnergyMultipliers mu(problem.agents());
  for (int i = 0; i < problem.agents(); ++i) mu[i].assign(EnergyTargetCount(problem.costs[i]), 0.0);
  return mu;
}

void UpdateEnergyMultipliers(const AgentCost& cost, const double* x, const unsigned char* active,
                             double weight, double* mu) {
  const auto* c = std::get_if<PevStationCost>(&cost);
  if (c == nullptr) return;
  for (size_t j = 0; j < c->targets.size(); ++j) {
    const EnergyTarget& target = c->targets[j];
    const double e = c->Shortfall(target, x, active);
    mu[j] = std::clamp(mu[j] + 2.0 * weight * e, -target.value_per_kwh, target.value_per_kwh);
  }
}

void UpdateEnergyMultipliers(const Problem& problem, const AgentMatrix& x, double weight, EnergyMultipliers* mu) {
  for (int i = 0; i < problem.agents(); ++i)
    if (!(*mu)[i].empty())
      UpdateEnergyMultipliers(problem.costs[i], x.row(i).data(), problem.ActiveRow(i), weight, (*mu)[i].data());
}

}  // namespace pevsched
