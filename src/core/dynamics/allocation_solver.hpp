#pragma once
// Runs one dynamics on one instance, all agents in one process: the simulator's engine and the
// reference the fleet must reproduce. No files, no clock.
#include <functional>
#include <string>

#include "core/dynamics/allocation_instance.hpp"
#include "core/dynamics/dynamics_options.hpp"
#include "core/graph/edge_schedule.hpp"
#include "core/graph/graph.hpp"
#include "core/noise/noise_model.hpp"
#include "core/problem/energy_multipliers.hpp"
#include "core/problem/problem.hpp"
#include "core/termination/termination.hpp"

namespace pevsched {

// The state at the start of iteration k: x(k) and z(k) = grad f(x(k)) / a.
struct IterationView {
  int64_t iteration;
  double time;
  const AgentMatrix& x;
  const AgentMatrix& z;
};
using IterationObserver = std::function<void(const IterationView&)>;

struct AllocationSummary {
  DynamicsKind dynamics = DynamicsKind::kSign;
  Accounting mode = Accounting::kEdge;
  TerminationCriterion criterion = TerminationCriterion::kIterationBudget;
  int64_t iterations = 0;       // iterations taken; the result is x(iterations)
  double time = 0.0;            // iterations · dt
  int64_t result_iteration = 0; // which iterate is returned (drift stops return the last clean one)
  AgentMatrix x;
  double cost = 0.0;            // F(x)
  double max_balance_error = 0.0;  // relative, over every monitored iterate up to the result
  double final_spread = 0.0;    // true spread of z at the result
  double epsilon_bound = 0.0;   // the paper's dt/(2 min a) · max_i sum_j W_ij
  double alpha = 0.0, beta = 0.0;  // accel-linear's step and momentum as used
  EnergyMultipliers multipliers;   // every agent's multipliers at the end (what the next horizon can carry)

  std::string BriefReport() const;
};

// The paper's chattering bound ε ≤ dt/(2·min_i a_i)·max_i Σ_j W_ij.
double EpsilonBound(const Problem& problem, const Graph& graph, double dt);

class AllocationSolver {
 public:
  AllocationSolver(const Problem& problem, const Graph& graph, const EdgeSchedule& schedule,
                   const NoiseModel& noise, const DynamicsOptions& dynamics,
                   const TerminationOptions& termination);
  // The instance's pieces; `instance` must outlive the solver (its x0 is Solve()'s usual start).
  explicit AllocationSolver(const AllocationInstance& instance);

  // Checks that the pieces fit together (sizes, options). Solve() requires it.
  bool IsValid(std::string* error) const;

  // Iterates from the feasible start x0. The observer sees every iterate.
  AllocationSummary Solve(const AgentMatrix& x0, const IterationObserver& observer = {}) const;
  // The multipliers Solve starts from (empty, the default: all 0); must outlive the solver.
  // The instance constructor takes the instance's multipliers0.
  void set_start_multipliers(const EnergyMultipliers* mu) { multipliers0_ = mu; }

  // Balance is checked every `monitor_every` iterations (0: only at the end). Benchmarks turn
  // it off to time the kernel alone.
  void set_monitor_every(int every) { monitor_every_ = every; }

 private:
  const Problem& problem_;
  const Graph& graph_;
  const EdgeSchedule& schedule_;
  NoiseModel noise_;  // a value: it is only its options
  DynamicsOptions dynamics_;
  TerminationOptions termination_;
  int monitor_every_ = 1;
  const EnergyMultipliers* multipliers0_ = nullptr;
};

}  // namespace pevsched
