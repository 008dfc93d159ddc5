#include "fleet/problem_messages.hpp"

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
    m.energy_kwh = s->energy_kwh;
    m.eta = s->eta;
    m.departure_slot = s->departure_slot;
    m.energy_weight = s->energy_weight;
    m.p_max_kw = s->p_max_kw;
    m.penalty_kind = s->penalty.kind == PenaltyKind::kHinge ? pev::agent_problem_t::PENALTY_HINGE
                                                            : pev::agent_problem_t::PENALTY_SQUARED_HINGE;
    m.penalty_weight = s->penalty.weight;
  } else if (const auto* g = std::get_if<GridAgentCost>(&p.costs[agent])) {
    m.family = pev::agent_problem_t::FAMILY_GRID;
    m.grid_mode = g->mode == GridMode::kTracking ? pev::agent_problem_t::GRID_TRACKING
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
      g.quadratic = m.grid_quadratic;
      g.sigma_g = m.grid_sigma;
      p->costs.emplace_back(g);
    } else {
      PevStationCost s;
      s.price_per_kwh = Eigen::Map<const Eigen::VectorXd>(m.price_per_kwh.data(), T);
      s.slot_h = m.slot_h;
      s.gamma = m.gamma;
      s.energy_kwh = m.energy_kwh;
      s.eta = m.eta;
      s.departure_slot = m.departure_slot;
      s.energy_weight = m.energy_weight;
      s.p_max_kw = m.p_max_kw;
      s.penalty = {m.penalty_kind == pev::agent_problem_t::PENALTY_HINGE ? PenaltyKind::kHinge
                                                                          : PenaltyKind::kSquaredHinge,
                   m.penalty_weight};
      p->costs.emplace_back(s);
    }
  }
  return p->IsValid(error);
}

}  // namespace pevsched
