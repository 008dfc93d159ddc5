#include "fleet/plan_builder.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/problem/hard_limits.hpp"

namespace pevsched {
namespace {

// One note for every station left out, short whatever their number: the reason travels in
// plan_t, whose text the receive screen limits to kMaxTextBytes (plan.json lists them all).
std::string MissingNote(const std::vector<int>& missing) {
  if (missing.size() == 1)
    return fmt::format("station {} sent no final allocation: its share moved to the grid agent", missing[0]);
  std::string list;
  for (size_t k = 0; k < missing.size() && k < 8; ++k) list += (k ? ", " : "") + std::to_string(missing[k]);
  if (missing.size() > 8) list += ", ...";
  return fmt::format("{} stations sent no final allocation ({}): their shares moved to the grid agent",
                     missing.size(), list);
}

}  // namespace

namespace {

// What the peer of edge `e` has applied, by slot: from the peer's allocation, its last
// gradient's echoes, or (the peer is the grid agent) the grid's own counters.
const std::vector<double>* PeerApplied(const FleetHorizon& h, const FleetInbox& inbox,
                                       const NegotiationResult& grid, int e) {
  const Edge& edge = h.graph.edges[e];
  const int owner = edge.i, peer = edge.j;
  if (peer == h.stations) {
    for (size_t n = 0; n < grid.edges.size(); ++n)
      if (grid.edges[n].edge == e) return &grid.counters[n];
    return nullptr;
  }
  if (const pev::allocation_t* a = inbox.Allocation(peer))
    for (int r = 0; r < a->num_edges; ++r)
      if (a->peer[r] == owner && !a->owner[r]) return &a->applied[r];
  if (const pev::gradient_t* g = inbox.LastGradient(peer))
    for (int r = 0; r < g->num_echoes; ++r)
      if (g->echo_owner[r] == owner) return &g->echo_applied[r];
  return nullptr;
}

// Each station's final allocation, else its last gradient's x (it is then missing); the grid's own.
void GatherAllocations(const FleetHorizon& h, const FleetInbox& inbox, const NegotiationResult& grid,
                       PlanResult* plan) {
  const int n = h.stations;
  for (int i = 0; i < n; ++i) {
    if (const pev::allocation_t* a = inbox.Allocation(i)) {
      std::copy(a->x.begin(), a->x.end(), plan->x.row(i).data());
    } else {
      plan->missing.push_back(i);
      if (const pev::gradient_t* g = inbox.LastGradient(i))
        std::copy(g->x.begin(), g->x.end(), plan->x.row(i).data());
    }
  }
  std::copy(grid.x.begin(), grid.x.end(), plan->x.row(n).data());
}

// Edge accounting: x rebuilt from x0 and every edge's applied flux (one number per edge, both
// ends agree); reconciliation_max is how far the agents' own rows were from it.
void RebuildFromEdges(const FleetHorizon& h, const FleetInbox& inbox, const NegotiationResult& grid,
                      PlanResult* plan) {
  const Problem& p = h.problem;
  AgentMatrix rebuilt = h.x0;
  for (size_t e = 0; e < h.graph.edges.size(); ++e) {
    const std::vector<double>* applied = PeerApplied(h, inbox, grid, static_cast<int>(e));
    if (!applied) continue;
    const Edge& edge = h.graph.edges[e];
    for (int t = 0; t < p.slots; ++t) {
      rebuilt(edge.i, t) -= (*applied)[t] / p.a[edge.i];
      rebuilt(edge.j, t) += (*applied)[t] / p.a[edge.j];
    }
  }
  for (int i = 0; i <= h.stations; ++i)
    if (std::find(plan->missing.begin(), plan->missing.end(), i) == plan->missing.end())
      plan->reconciliation_max =
          std::max(plan->reconciliation_max, (rebuilt.row(i) - plan->x.row(i)).cwiseAbs().maxCoeff());
  plan->x = rebuilt;
}

// A station that did not finish cannot be trusted to charge: its share goes to the grid.
void MoveMissingToGrid(const Problem& p, int n, PlanResult* plan, std::vector<std::string>* notes) {
  for (int i : plan->missing) {
    for (int t = 0; t < p.slots; ++t) {
      plan->x(n, t) += p.a[i] * plan->x(i, t) / p.a[n];
      plan->x(i, t) = 0.0;
    }
  }
  if (!plan->missing.empty()) notes->push_back(MissingNote(plan->missing));
}

// Close the balance through the grid agent: round-off in edge accounting, drift in node.
void CloseBalance(const Problem& p, int n, PlanResult* plan, std::vector<std::string>* notes) {
  double correction = 0.0;
  for (int t = 0; t < p.slots; ++t) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i)
      if (p.IsActive(i, t)) sum += p.a[i] * plan->x(i, t);
    const double s = (p.b[t] - sum) / p.a[n];
    correction = std::max(correction, std::fabs(s - plan->x(n, t)));
    plan->x(n, t) = s;
  }
  if (correction > 1e-9 * std::max(p.b.cwiseAbs().maxCoeff(), 1.0))
    notes->push_back(fmt::format("grid agent absorbed an imbalance of {:.3g} kW", correction));
}

}  // namespace

PlanResult BuildPlan(const FleetHorizon& h, const FleetInbox& inbox, const NegotiationResult& grid) {
  const Problem& p = h.problem;
  const int n = h.stations;
  PlanResult plan;
  plan.x = AgentMatrix::Zero(n + 1, p.slots);
  std::vector<std::string> notes;
  GatherAllocations(h, inbox, grid, &plan);
  if (h.dynamics.mode == Accounting::kEdge) RebuildFromEdges(h, inbox, grid, &plan);
  MoveMissingToGrid(p, n, &plan, &notes);
  CloseBalance(p, n, &plan, &notes);
  // The hard limits: every x in its EV's box, no session over its need, the cap in capacity
  // mode; the grid agent takes back what the stations give up, so the balance stays exact.
  plan.negotiated = plan.x;
  if (plan.x.allFinite()) {
    const HardLimitsReport moved = ProjectOntoHardLimits(p, n, &plan.x);
    plan.projection_kw = moved.moved_kw;
    plan.projection_total_kw = moved.moved_total_kw;
  }
  plan.committed = PlanCanCommit(p, plan.x, &plan.balance_error_rel);
  if (!plan.committed) notes.push_back("plan does not balance: the previous plan stays in force");
  for (const std::string& note : notes) plan.reason += (plan.reason.empty() ? "" : "; ") + note;
  return plan;
}

bool PlanCanCommit(const Problem& p, const AgentMatrix& x, double* balance_error_rel) {
  *balance_error_rel = BalanceErrorRel(p, x);
  return x.allFinite() && *balance_error_rel <= 1e-9;
}

}  // namespace pevsched
