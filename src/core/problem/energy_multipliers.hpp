#pragma once
// The method of multipliers on the firm energy targets (docs/design.md §3.4).
//
// The exact target u(e) = v|e| + w e^2 is stiff along a session's sum of slots and kinked at
// e = 0, and fixed-step sign dynamics stall on it. So each station keeps one local multiplier
// per target and smooths the kink the augmented-Lagrangian way: the slope the dynamics see is
//   clamp(mu_j + 2c e_j, -v_j, v_j) + 2w e_j      (the gradient of the Moreau envelope of v|e|)
// and every few iterations the station moves
//   mu_j <- clamp(mu_j + 2c e_j, -v_j, v_j).
// Its fixed points are exactly the optimality conditions of the true cost: e_j > 0 forces
// mu_j = v_j (slope v + 2we), e_j < 0 forces mu_j = -v_j, and e_j = 0 leaves mu_j anywhere in
// [-v_j, v_j], the subdifferential of v|e| there. So the optimum, F* and the Ipopt benchmark are
// those of the true cost; only the path to it changes. The AL weight c is the dynamics'
// multiplier_weight, independent of the objective's w, so a small w (shortfalls concentrated
// on the sessions that leave first) does not slow the multipliers down. No message carries mu:
// it is a function of the station's own iterates, identical in the simulator and in the fleet.
//
// The same method holds the `exact` limits (penalty.hpp): a station's box 0 <= x <= p_max and
// the grid agent's cap s >= 0. Each limit u <= 0 has lambda >= 0, moved with the same period as
//   lambda <- max(0, lambda + 2*sigma*u)
// (sigma the limit's squared-hinge weight), and the dynamics see the slope max(0, lambda +
// 2*sigma*u). Fixed points: u < 0 with lambda = 0, or u = 0 with lambda >= 0 (complementarity).
// MultiplierCount (agent_cost.hpp) gives the layout.
#include <cstdint>
#include <string>
#include <vector>

#include "core/problem/problem.hpp"

namespace pevsched {

// Per agent, MultiplierCount(cost, T) multipliers (empty rows for agents without any), all 0.
using EnergyMultipliers = std::vector<std::vector<double>>;
EnergyMultipliers ZeroEnergyMultipliers(const Problem& problem);
// Where the dynamics start: a copy of `start`, or all 0 when it is null or empty.
EnergyMultipliers StartMultipliers(const Problem& problem, const EnergyMultipliers* start);
// Whether `mu` (empty: all 0) fits the problem: MultiplierCount entries per agent, each finite,
// a target's within [-v_j, v_j], a limit's >= 0 (the set the updates below keep them in).
bool MultipliersFit(const Problem& problem, const EnergyMultipliers& mu, std::string* error);

// One agent's update from its own x over `slots` slots (mu has MultiplierCount(cost, slots)
// entries); `weight` is the targets' c, the limits use their own sigma.
void UpdateEnergyMultipliers(const AgentCost& cost, const double* x, const unsigned char* active, int slots,
                             double weight, double* mu);

// Every agent's update.
void UpdateEnergyMultipliers(const Problem& problem, const AgentMatrix& x, double weight, EnergyMultipliers* mu);

// Whether iteration k moves the multipliers: every `every` iterations from k = 0 (0: never, so
// the dynamics run on the true subgradient).
inline bool MultiplierUpdateDue(int every, int64_t k) { return every > 0 && k % every == 0; }

}  // namespace pevsched
