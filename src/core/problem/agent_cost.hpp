#pragma once
// The cost families an agent can own. Plain parameter structs in a variant, so that the Ipopt
// benchmark, the simulator, the fleet and the writers all see the same data (osqp-cpp style).
#include <variant>

#include <Eigen/Core>

#include "core/problem/penalty.hpp"

namespace pevsched {

// The paper's family, applied to every slot: g x^2 + c x + h(x - x_max) + h(x_min - x).
struct QuadraticBoxCost {
  double g = 0.0;  // > 0
  double c = 0.0;
  double x_min = 0.0;
  double x_max = 0.0;
  Penalty penalty;
};

// A charging station over a horizon (DESIGN.md §3). Slots are relative to the horizon start.
//   sum_t [price(t)*slot_h*x(t) + gamma*x(t)^2] + energy_weight*(energy_kwh - eta*slot_h*sum_{t<d} x(t))_+^2
//   + penalty * sum_t [h(x(t) - p_max_kw) + h(-x(t))]
struct PevStationCost {
  Eigen::VectorXd price_per_kwh;  // length T
  double slot_h = 0.25;
  double gamma = 0.0;             // > 0, battery wear, keeps the cost strictly convex
  double energy_kwh = 0.0;        // remaining need E_i
  double eta = 1.0;
  int departure_slot = 0;         // d_i: the energy term counts slots t < d_i
  double energy_weight = 0.0;     // w_i
  double p_max_kw = 0.0;
  Penalty penalty{PenaltyKind::kSquaredHinge, 1.0};
};

enum class GridMode { kTracking, kCapacity };
const char* ToString(GridMode mode);

// The aggregator's slack s(t): tracking kappa*sum s^2, or capacity eps*sum s^2 + sigma_g*sum h(-s)^2.
struct GridAgentCost {
  GridMode mode = GridMode::kCapacity;
  double quadratic = 1e-3;  // kappa (tracking) or eps (capacity)
  double sigma_g = 0.0;     // capacity only: squared-hinge weight on s < 0
};

using AgentCost = std::variant<QuadraticBoxCost, PevStationCost, GridAgentCost>;

// f_i(x) summed over the slots where active[t] != 0; inactive slots are held at 0 as a fact.
// `active` may be null, meaning every slot.
double CostValue(const AgentCost& cost, const double* x, const unsigned char* active, int slots);

// A subgradient of f_i at x into grad (length slots); inactive slots get 0.
void CostGradient(const AgentCost& cost, const double* x, const unsigned char* active, int slots,
                  double* grad);

// A lower bound on the curvature of the smooth part (used to tune accel-linear).
double CostCurvature(const AgentCost& cost);

}  // namespace pevsched
