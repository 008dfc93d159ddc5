#include "core/dynamics/agent_dynamics.hpp"

#include <type_traits>

#include "core/dynamics/edge_update.hpp"
#include "core/problem/energy_multipliers.hpp"

namespace pevsched {
namespace {

std::vector<double> MaskRow(const Problem& p, int agent) {
  std::vector<double> row(p.slots);
  for (int t = 0; t < p.slots; ++t) row[t] = p.IsActive(agent, t) ? 1.0 : 0.0;
  return row;
}

}  // namespace

AgentDynamics::AgentDynamics(const AllocationInstance& instance, int self)
    : in_(instance),
      self_(self),
      T_(instance.problem.slots),
      inv_a_(1.0 / instance.problem.a[self]),
      edge_mode_(instance.dynamics.mode == Accounting::kEdge),
      step_(ResolveStep(instance.dynamics, instance.problem, instance.graph)),
      noise_(instance.noise) {
  const Problem& p = in_.problem;
  for (size_t e = 0; e < in_.graph.edges.size(); ++e) {
    const Edge& edge = in_.graph.edges[e];
    if (edge.i == self_) edges_.push_back({static_cast<int>(e), edge.j, edge.w, true});
    if (edge.j == self_) edges_.push_back({static_cast<int>(e), edge.i, edge.w, false});
  }
  if (!p.active.empty()) {
    mask_ = MaskRow(p, self_);
    for (const IncidentEdge& e : edges_) peer_mask_.push_back(MaskRow(p, e.peer));
  }
  counters_.assign(edges_.size(), std::vector<double>(T_, 0.0));
  applied_through_.assign(edges_.size(), -1);
  delta_.resize(edges_.size());
  if (in_.dynamics.kind == DynamicsKind::kAdaptiveSign) adaptive_.Reset(edges_.size(), T_, step_.dt, false);
  x_.assign(in_.x0.row(self_).data(), in_.x0.row(self_).data() + T_);
  x_prev_ = x_;
  x_before_ = x_;
  if (in_.multipliers0.empty()) multipliers_.assign(MultiplierCount(p.costs[self_], p.slots), 0.0);
  else multipliers_ = in_.multipliers0[self_];
}

void AgentDynamics::ComputeGradient(int64_t k) {
  const AgentCost& cost = in_.problem.costs[self_];
  const unsigned char* active = in_.problem.ActiveRow(self_);
  const int every = in_.dynamics.multiplier_every;
  const double weight = in_.dynamics.multiplier_weight;
  if (MultiplierUpdateDue(every, k)) UpdateEnergyMultipliers(cost, x_.data(), active, T_, weight, multipliers_.data());
  z_.resize(T_);
  CostGradient(cost, x_.data(), active, T_, z_.data(),
               every > 0 && !multipliers_.empty() ? multipliers_.data() : nullptr, weight);
  for (int t = 0; t < T_; ++t) z_[t] *= inv_a_;
}

void AgentDynamics::BeginStep() {
  x_before_ = x_;
  for (std::vector<double>& d : delta_) d.clear();
  if (in_.dynamics.kind != DynamicsKind::kAccelLinear) return;
  momentum_.resize(T_);
  TakeMomentum(step_.beta, x_.data(), x_prev_.data(), momentum_.data(), x_.size());
}

void AgentDynamics::ComputeFlux(size_t n, int64_t k, const double* peer_z) {
  const IncidentEdge& e = edges_[n];
  if (!Computes(n) || !peer_z || !in_.schedule.IsActive(e.edge, k)) return;
  EdgeSide side;
  side.zi = e.owner ? z_.data() : peer_z;
  side.zj = e.owner ? peer_z : z_.data();
  const bool masked = !mask_.empty();
  if (masked) {
    side.mi = e.owner ? mask_.data() : peer_mask_[n].data();
    side.mj = e.owner ? peer_mask_[n].data() : mask_.data();
  }
  side.noise = noise_.Stream(self_, e.peer, static_cast<uint64_t>(k));
  side.w = e.w;
  if (!adaptive_.step[0].empty()) {
    side.step = adaptive_.step[0].data() + n * T_;
    side.last_sign = adaptive_.last_sign[0].data() + n * T_;
  }
  std::vector<double>& d = delta_[n];
  d.assign(T_, 0.0);
  VisitRule(in_.dynamics, step_, [&](const auto& rule) {
    WithFlags(e.owner, noise_.enabled(), masked, [&](auto owner, auto noisy, auto with_mask) {
      UpdateEdgeSide<decltype(owner)::value, decltype(noisy)::value, decltype(with_mask)::value>(
          rule, side, T_, [&](int t, double q) { d[t] = q; });
    });
  });
  if (e.owner && edge_mode_)
    for (int t = 0; t < T_; ++t) counters_[n][t] += d[t];
}

void AgentDynamics::ApplyOwnerFlux(size_t n, int64_t iteration, bool in_step,
                                   const std::vector<double>& last,
                                   const std::vector<double>& cumulative) {
  std::vector<double>& d = delta_[n];
  d.assign(T_, 0.0);
  for (int t = 0; t < T_; ++t) d[t] = in_step ? last[t] : cumulative[t] - counters_[n][t];
  counters_[n] = cumulative;
  applied_through_[n] = iteration;
}

void AgentDynamics::FinishStep() {
  for (size_t n = 0; n < edges_.size(); ++n) {
    if (delta_[n].empty()) continue;
    const bool at_holder = Computes(n);
    for (int t = 0; t < T_; ++t) ApplyFlux(at_holder, delta_[n][t], inv_a_, &x_[t]);
  }
  if (!momentum_.empty()) AddMomentum(momentum_.data(), x_.data(), x_.size());
}

}  // namespace pevsched
