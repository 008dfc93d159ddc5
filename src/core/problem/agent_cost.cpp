#include "core/problem/agent_cost.hpp"

#include <algorithm>

namespace pevsched {
namespace {

inline bool On(const unsigned char* active, int t) { return active == nullptr || active[t] != 0; }

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

double PevUnmetEnergy(const PevStationCost& c, const double* x, const unsigned char* active,
                      int slots) {
  double delivered = 0.0;
  const int until = std::min(c.departure_slot, slots);
  for (int t = 0; t < until; ++t)
    if (On(active, t)) delivered += x[t];
  return c.energy_kwh - c.eta * c.slot_h * delivered;
}

}  // namespace

const char* ToString(PenaltyKind kind) {
  return kind == PenaltyKind::kHinge ? "hinge" : "squared_hinge";
}

const char* ToString(GridMode mode) {
  return mode == GridMode::kTracking ? "tracking" : "capacity";
}

double CostValue(const AgentCost& cost, const double* x, const unsigned char* active, int slots) {
  return std::visit(
      Overloaded{
          [&](const QuadraticBoxCost& c) {
            double f = 0.0;
            for (int t = 0; t < slots; ++t) {
              if (!On(active, t)) continue;
              const double v = x[t];
              f += c.g * v * v + c.c * v + c.penalty.Value(v - c.x_max) +
                   c.penalty.Value(c.x_min - v);
            }
            return f;
          },
          [&](const PevStationCost& c) {
            double f = 0.0;
            for (int t = 0; t < slots; ++t) {
              if (!On(active, t)) continue;
              const double v = x[t];
              f += c.price_per_kwh[t] * c.slot_h * v + c.gamma * v * v +
                   c.penalty.Value(v - c.p_max_kw) + c.penalty.Value(-v);
            }
            const double unmet = std::max(PevUnmetEnergy(c, x, active, slots), 0.0);
            return f + c.energy_weight * unmet * unmet;
          },
          [&](const GridAgentCost& c) {
            double f = 0.0;
            for (int t = 0; t < slots; ++t) {
              if (!On(active, t)) continue;
              const double s = x[t];
              f += c.quadratic * s * s;
              if (c.mode == GridMode::kCapacity) {
                const double neg = std::max(-s, 0.0);
                f += c.sigma_g * neg * neg;
              }
            }
            return f;
          },
      },
      cost);
}

void CostGradient(const AgentCost& cost, const double* x, const unsigned char* active, int slots,
                  double* grad) {
  std::visit(
      Overloaded{
          [&](const QuadraticBoxCost& c) {
            for (int t = 0; t < slots; ++t) {
              const double v = x[t];
              grad[t] = On(active, t) ? 2.0 * c.g * v + c.c + c.penalty.Derivative(v - c.x_max) -
                                            c.penalty.Derivative(c.x_min - v)
                                      : 0.0;
            }
          },
          [&](const PevStationCost& c) {
            const double unmet = std::max(PevUnmetEnergy(c, x, active, slots), 0.0);
            const double energy_slope = -2.0 * c.energy_weight * unmet * c.eta * c.slot_h;
            for (int t = 0; t < slots; ++t) {
              if (!On(active, t)) {
                grad[t] = 0.0;
                continue;
              }
              const double v = x[t];
              grad[t] = c.price_per_kwh[t] * c.slot_h + 2.0 * c.gamma * v +
                        c.penalty.Derivative(v - c.p_max_kw) - c.penalty.Derivative(-v) +
                        (t < c.departure_slot ? energy_slope : 0.0);
            }
          },
          [&](const GridAgentCost& c) {
            for (int t = 0; t < slots; ++t) {
              if (!On(active, t)) {
                grad[t] = 0.0;
                continue;
              }
              const double s = x[t];
              grad[t] = 2.0 * c.quadratic * s;
              if (c.mode == GridMode::kCapacity) grad[t] -= 2.0 * c.sigma_g * std::max(-s, 0.0);
            }
          },
      },
      cost);
}

double CostCurvature(const AgentCost& cost) {
  return std::visit(Overloaded{
                        [](const QuadraticBoxCost& c) { return 2.0 * c.g; },
                        [](const PevStationCost& c) { return 2.0 * c.gamma; },
                        [](const GridAgentCost& c) { return 2.0 * c.quadratic; },
                    },
                    cost);
}

}  // namespace pevsched
