#include "core/problem/problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace pevsched {

bool Problem::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (slots < 1) return fail("slots must be >= 1");
  if (a.size() < 1) return fail("at least one agent is needed");
  if (static_cast<int>(costs.size()) != agents()) return fail("one cost per agent is needed");
  if (b.size() != slots) return fail("b must have one entry per slot");
  if (!active.empty() && active.size() != static_cast<size_t>(agents()) * slots)
    return fail("active must be n x T");
  for (int i = 0; i < agents(); ++i)
    if (!(a[i] > 0.0) || !std::isfinite(a[i])) return fail("a_i must be finite and > 0");
  for (int t = 0; t < slots; ++t)
    if (!std::isfinite(b[t])) return fail("b must be finite");
  for (const auto& c : costs) {
    if (const auto* q = std::get_if<QuadraticBoxCost>(&c)) {
      if (!(q->g > 0.0)) return fail("quadratic_box: g must be > 0 (strict convexity)");
      if (!(q->x_min <= q->x_max)) return fail("quadratic_box: x_min must be <= x_max");
    } else if (const auto* p = std::get_if<PevStationCost>(&c)) {
      if (!(p->gamma > 0.0)) return fail("pev_station: gamma must be > 0");
      if (p->price_per_kwh.size() != slots) return fail("pev_station: one price per slot");
      if (!(p->energy_weight > 0.0)) return fail("pev_station: energy weight must be > 0");
      int end = 0;
      for (const EnergyTarget& target : p->targets) {
        if (target.from_slot < end || target.to_slot < target.from_slot || target.to_slot > slots)
          return fail("pev_station: target windows must be ascending, disjoint and inside the horizon");
        if (!(target.value_per_kwh > 0.0) || !std::isfinite(target.value_per_kwh))
          return fail("pev_station: a target's value of unserved energy must be finite and > 0");
        if (!(target.surplus_kwh >= 0.0) || !std::isfinite(target.surplus_kwh))
          return fail("pev_station: a target's surplus must be finite and >= 0");
        if (!(target.p_max_kw >= 0.0) || !std::isfinite(target.p_max_kw) || !std::isfinite(target.energy_kwh))
          return fail("pev_station: a target's energy and power limit must be finite (p_max >= 0)");
        end = target.to_slot;
      }
    } else if (const auto* g = std::get_if<GridAgentCost>(&c)) {
      if (!(g->quadratic > 0.0)) return fail("grid: quadratic weight must be > 0");
    }
  }
  return true;
}

double TotalCost(const Problem& problem, const AgentMatrix& x) {
  double f = 0.0;
  for (int i = 0; i < problem.agents(); ++i)
    f += CostValue(problem.costs[i], x.row(i).data(), problem.ActiveRow(i), problem.slots);
  return f;
}

void ScaledGradients(const Problem& problem, const AgentMatrix& x, AgentMatrix* z,
                     const std::vector<std::vector<double>>* multipliers, double multiplier_weight) {
  z->resize(problem.agents(), problem.slots);
  for (int i = 0; i < problem.agents(); ++i) {
    double* zi = z->row(i).data();
    const double* mu = multipliers && !(*multipliers)[i].empty() ? (*multipliers)[i].data() : nullptr;
    CostGradient(problem.costs[i], x.row(i).data(), problem.ActiveRow(i), problem.slots, zi, mu, multiplier_weight);
    const double inv_a = 1.0 / problem.a[i];
    for (int t = 0; t < problem.slots; ++t) zi[t] *= inv_a;
  }
}

double BalanceErrorAbs(const Problem& problem, const AgentMatrix& x) {
  Eigen::VectorXd sum = -problem.b;
  for (int i = 0; i < problem.agents(); ++i)
    for (int t = 0; t < problem.slots; ++t)
      if (problem.IsActive(i, t)) sum[t] += problem.a[i] * x(i, t);
  return sum.cwiseAbs().maxCoeff();
}

double BalanceErrorRel(const Problem& problem, const AgentMatrix& x) {
  return BalanceErrorAbs(problem, x) / std::max(problem.b.cwiseAbs().maxCoeff(), 1.0);
}

double GradientSpread(const Problem& problem, const AgentMatrix& z) {
  double spread = 0.0;
  for (int t = 0; t < problem.slots; ++t) {
    double hi = -std::numeric_limits<double>::infinity();
    double lo = std::numeric_limits<double>::infinity();
    for (int i = 0; i < problem.agents(); ++i) {
      if (!problem.IsActive(i, t)) continue;
      hi = std::max(hi, z(i, t));
      lo = std::min(lo, z(i, t));
    }
    if (hi >= lo) spread = std::max(spread, hi - lo);
  }
  return spread;
}

AgentMatrix EqualShareStart(const Problem& problem) {
  AgentMatrix x = AgentMatrix::Zero(problem.agents(), problem.slots);
  for (int t = 0; t < problem.slots; ++t) {
    double weight = 0.0;
    for (int i = 0; i < problem.agents(); ++i)
      if (problem.IsActive(i, t)) weight += problem.a[i];
    if (weight <= 0.0) continue;
    for (int i = 0; i < problem.agents(); ++i)
      if (problem.IsActive(i, t)) x(i, t) = problem.b[t] / weight;
  }
  return x;
}

}  // namespace pevsched
