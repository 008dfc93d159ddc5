#pragma once
// pev-grid's last step: from the agents' final allocations (and, for a station that died, its
// last gradient message) build a plan that balances Σ a_i x_i + s = P exactly, or say why not.
#include <string>
#include <vector>

#include "fleet/fleet_inbox.hpp"
#include "fleet/negotiation_agent.hpp"
#include "charging/horizon/fleet_horizon.hpp"

namespace pevsched {

struct PlanResult {
  AgentMatrix x;            // n + 1 rows (grid agent last), T columns
  AgentMatrix negotiated;   // x before the hard-limit projection (what the dynamics reached)
  bool committed = false;
  std::string reason;       // why it was not committed, or what was repaired
  double balance_error_rel = 0.0;     // of the plan as committed
  double reconciliation_max = 0.0;    // largest change the edge counters made to a reported x
  double projection_kw = 0.0;         // largest change the hard-limit projection made to an x
  double projection_total_kw = 0.0;   // its sum over stations and slots (kW·slot)
  std::vector<int> missing;           // stations without a final allocation
};

// In edge accounting every x_i is rebuilt from x0 and what each edge's peer applied, which
// balances by construction; the reported x only serve as a check. A station that died has its
// share handed to the grid agent (x = 0, s absorbs it), so the plan stays balanced. In node
// accounting the grid agent's s closes whatever imbalance the noise left. Last, the plan is
// projected onto the hard limits (core/problem/hard_limits.hpp), balance kept.
PlanResult BuildPlan(const FleetHorizon& h, const FleetInbox& inbox, const NegotiationResult& grid);

// The commit check: a plan (n + 1 rows) is committed only if it is finite and balances
// Σ a_i x_i = P to 1e-9 relative (BalanceErrorRel); `balance_error_rel` gets the error.
bool PlanCanCommit(const Problem& p, const AgentMatrix& x, double* balance_error_rel);

}  // namespace pevsched
