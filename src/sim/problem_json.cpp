#include "sim/problem_json.hpp"

#include <vector>

namespace pevsched {
namespace {

nlohmann::json PenaltyToJson(const Penalty& p) {
  return {{"kind", ToString(p.kind)}, {"weight", p.weight}};
}

std::vector<double> ToVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

nlohmann::json CostToJson(const AgentCost& cost) {
  if (const auto* c = std::get_if<QuadraticBoxCost>(&cost))
    return {{"family", "quadratic_box"},
            {"formula", "g*x^2 + c*x + h(x - x_max) + h(x_min - x), per slot"},
            {"g", c->g}, {"c", c->c}, {"x_min", c->x_min}, {"x_max", c->x_max},
            {"penalty", PenaltyToJson(c->penalty)}};
  if (const auto* c = std::get_if<PevStationCost>(&cost)) {
    nlohmann::json targets = nlohmann::json::array();
    for (const EnergyTarget& t : c->targets)
      targets.push_back({{"from_slot", t.from_slot}, {"to_slot", t.to_slot}, {"energy_kwh", t.energy_kwh},
                         {"p_max_kw", t.p_max_kw}, {"value_per_kwh", t.value_per_kwh}});
    return {{"family", "pev_station"},
            {"formula", "sum_t[price*slot_h*x + gamma*x^2] + sum_j [value_per_kwh_j*|e_j| + "
                        "energy_weight*e_j^2] + sum_j sum_{t in [from_j, to_j)} [h(x - p_max_kw_j) + h(-x)], "
                        "e_j = energy_kwh_j - eta*slot_h*sum_{t in [from_j, to_j)} x"},
            {"price_per_kwh", ToVector(c->price_per_kwh)}, {"slot_h", c->slot_h},
            {"gamma", c->gamma}, {"eta", c->eta}, {"energy_weight", c->energy_weight},
            {"targets", targets}, {"penalty", PenaltyToJson(c->penalty)}};
  }
  const auto& g = std::get<GridAgentCost>(cost);
  return {{"family", "grid"}, {"mode", ToString(g.mode)},
          {"formula", g.mode == GridMode::kTracking ? "quadratic*sum s^2"
                                                    : "quadratic*sum s^2 + sigma_g*sum max(-s,0)^2"},
          {"quadratic", g.quadratic}, {"sigma_g", g.sigma_g}};
}

nlohmann::json GraphToJson(const Graph& graph) {
  nlohmann::json edges = nlohmann::json::array();
  for (const Edge& e : graph.edges) edges.push_back({e.i, e.j, e.w});
  return {{"nodes", graph.nodes}, {"edges_ijw", edges}};
}

nlohmann::json ProblemToJson(const Problem& problem, const Graph& graph) {
  nlohmann::json agents = nlohmann::json::array();
  for (int i = 0; i < problem.agents(); ++i) {
    nlohmann::json a = CostToJson(problem.costs[i]);
    a["a"] = problem.a[i];
    if (!problem.active.empty()) {
      std::vector<int> slots;
      for (int t = 0; t < problem.slots; ++t)
        if (problem.IsActive(i, t)) slots.push_back(t);
      a["active_slots"] = slots;
    }
    agents.push_back(a);
  }
  return {{"objective", "minimise sum_i f_i(x_i) s.t. sum_i a_i x_i(t) = b(t) for every slot t; "
                        "h(u) = weight*max(u,0) (hinge) or weight*max(u,0)^2 (squared_hinge); "
                        "x_i(t) = 0 outside active_slots"},
          {"T", problem.slots},
          {"n", problem.agents()},
          {"b", ToVector(problem.b)},
          {"agents", agents},
          {"graph", GraphToJson(graph)}};
}

}  // namespace pevsched
