#include "protocol/problem_messages.hpp"

namespace pevsched {

pev::agent_problem_t AgentProblemMessage(const Problem& p, const AgentMatrix& x0, int agent) {
  pev::agent_problem_t m{};
  const int T = p.slots;
  m.slots = T;
  m.a = p.a[agent];
  m.active.resize(T);
  for (int t = 0; t < T; ++t) m.active[t] = p.IsActive(agent, t) ? 1 : 0;
  m.x0.assign(x0.row(agent).data(), x0.row(agent).data() + T);
  m.price_per_kwh.assign(T, 0.0);
  if (const auto* s = std::get_if<PevStationCost>(&p.costs[agent])) {
    m.family = pev::agent_problem_t::FAMILY_STATION;
    for (int t = 0; t < T; ++t) m.price_per_kwh[t] = s->price_per_kwh[t];
    m.slot_h = s->slot_h;
    m.gamma = s->gamma;
    m.eta = s->eta;
    m.energy_weight = s->energy_weight;
    m.num_targets = static_cast<int32_t>(s->targets.size());
    for (const EnergyTarget& target : s->targets) {
      m.target_from_slot.push_back(target.from_slot);
      m.target_to_slot.push_back(target.to_slot);
      m.target_energy_kwh.push_back(target.energy_kwh);
      m.target_p_max_kw.push_back(target.p_max_kw);
      m.target_value_per_kwh.push_back(target.value_per_kwh);
    }
    m.penalty_kind = s->penalty.kind == PenaltyKind::kHinge          ? pev::agent_problem_t::PENALTY_HINGE
                     : s->penalty.kind == PenaltyKind::kSquaredHinge ? pev::agent_problem_t::PENALTY_SQUARED_HINGE
                                                                     : pev::agent_problem_t::PENALTY_EXACT;
    m.penalty_weight = s->penalty.weight;
  } else if (const auto* g = std::get_if<GridAgentCost>(&p.costs[agent])) {
    m.family = pev::agent_problem_t::FAMILY_GRID;
    m.grid_mode = g->mode == GridMode::kTracking ? pev::agent_problem_t::GRID_TRACKING
                  : g->exact_cap                  ? pev::agent_problem_t::GRID_CAPACITY_EXACT
                                                  : pev::agent_problem_t::GRID_CAPACITY;
    m.grid_quadratic = g->quadratic;
    m.grid_sigma = g->sigma_g;
  }
  return m;
}

bool ProblemFromMessages(const std::vector<pev::agent_problem_t>& agents,
                         const std::vector<double>& b, Problem* p, std::string* error) {
  const int n = static_cast<int>(agents.size());
  const int T = static_cast<int>(b.size());
  p->slots = T;
  p->a.resize(n);
  p->b = Eigen::Map<const Eigen::VectorXd>(b.data(), T);
  p->costs.clear();
  p->active.assign(static_cast<size_t>(n) * T, 0);
  for (int i = 0; i < n; ++i) {
    const pev::agent_problem_t& m = agents[i];
    if (m.slots != T) {
      if (error) *error = "agent " + std::to_string(i) + " has the wrong number of slots";
      return false;
    }
    p->a[i] = m.a;
    for (int t = 0; t < T; ++t) p->active[static_cast<size_t>(i) * T + t] = m.active[t] ? 1 : 0;
    if (m.family == pev::agent_problem_t::FAMILY_GRID) {
      GridAgentCost g;
      g.mode = m.grid_mode == pev::agent_problem_t::GRID_TRACKING ? GridMode::kTracking : GridMode::kCapacity;
      g.exact_cap = m.grid_mode == pev::agent_problem_t::GRID_CAPACITY_EXACT;
      g.SetCapFloor(p->b);  // min(P, 0), from the announced P
      g.quadratic = m.grid_quadratic;
      g.sigma_g = m.grid_sigma;
      p->costs.emplace_back(g);
    } else {
      PevStationCost s;
      s.price_per_kwh = Eigen::Map<const Eigen::VectorXd>(m.price_per_kwh.data(), T);
      s.slot_h = m.slot_h;
      s.gamma = m.gamma;
      s.eta = m.eta;
      s.energy_weight = m.energy_weight;
      for (int j = 0; j < m.num_targets; ++j)
        s.targets.push_back({m.target_from_slot[j], m.target_to_slot[j], m.target_energy_kwh[j],
                             m.target_p_max_kw[j], m.target_value_per_kwh[j]});
      s.penalty = {m.penalty_kind == pev::agent_problem_t::PENALTY_HINGE          ? PenaltyKind::kHinge
                   : m.penalty_kind == pev::agent_problem_t::PENALTY_SQUARED_HINGE ? PenaltyKind::kSquaredHinge
                                                                                   : PenaltyKind::kExact,
                   m.penalty_weight};
      p->costs.emplace_back(s);
    }
  }
  return p->IsValid(error);
}

}  // namespace pevsched
