#include "core/dynamics/allocation_solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/dynamics/resolved_step.hpp"
#include "core/problem/optimality_gap.hpp"
#include "core/dynamics/adaptive_step.hpp"
#include "core/dynamics/edge_kernel.hpp"
#include "core/dynamics/edge_update.hpp"
#include "core/problem/energy_multipliers.hpp"
#include "core/termination/spread_consensus.hpp"

namespace pevsched {
namespace {

// Dense eigen-decomposition is O(n^3); beyond this, accel-linear needs explicit alpha and beta.
constexpr int kMaxAgentsForAutoTuning = 3000;

// One round of fluxes, the run-time choices (rule, accounting, noise, masks) made once.
void ApplyFluxes(const KernelContext& ctx, const DynamicsOptions& dynamics, const ResolvedStep& step,
                 int64_t k, const AgentMatrix& z, AgentMatrix* x, AdaptiveStepState* adaptive) {
  VisitRule(dynamics, step, [&](const auto& rule) {
    using Rule = std::decay_t<decltype(rule)>;
    WithFlags(dynamics.mode == Accounting::kEdge, ctx.noise->enabled(), ctx.active != nullptr,
              [&](auto edge, auto noisy, auto masked) {
                ApplyEdgeFluxes<Rule, decltype(edge)::value, decltype(noisy)::value,
                                decltype(masked)::value>(ctx, rule, k, z, x, adaptive);
              });
  });
}

bool AllFinite(const AgentMatrix& x) { return x.allFinite(); }

}  // namespace

double EpsilonBound(const Problem& problem, const Graph& graph, double dt) {
  return EpsilonBound(dt, problem.a.minCoeff(), graph.MaxWeightedDegree());
}

std::string AllocationSummary::BriefReport() const {
  std::ostringstream os;
  os << ToString(dynamics) << "/" << ToString(mode) << ": " << ToString(criterion) << " after "
     << iterations << " iterations (t = " << time << "), F = " << cost
     << ", max balance error = " << max_balance_error << ", spread = " << final_spread
     << ", epsilon bound = " << epsilon_bound;
  return os.str();
}

AllocationSolver::AllocationSolver(const Problem& problem, const Graph& graph,
                                   const EdgeSchedule& schedule, const NoiseModel& noise,
                                   const DynamicsOptions& dynamics,
                                   const TerminationOptions& termination)
    : problem_(problem),
      graph_(graph),
      schedule_(schedule),
      noise_(noise),
      dynamics_(dynamics),
      termination_(termination) {}

AllocationSolver::AllocationSolver(const AllocationInstance& in)
    : AllocationSolver(in.problem, in.graph, in.schedule, NoiseModel(in.noise), in.dynamics,
                       in.termination) {
  if (!in.multipliers0.empty()) multipliers0_ = &in.multipliers0;
}

bool AllocationSolver::IsValid(std::string* error) const {
  if (!problem_.IsValid(error) || !dynamics_.IsValid(error) || !termination_.IsValid(error) ||
      !noise_.options().IsValid(error))
    return false;
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (graph_.nodes != problem_.agents()) return fail("graph and problem disagree on n");
  if (multipliers0_ && !MultipliersFit(problem_, *multipliers0_, error)) return false;
  if (dynamics_.kind == DynamicsKind::kAccelLinear &&
      (dynamics_.alpha <= 0.0 || dynamics_.beta < 0.0) &&
      problem_.agents() > kMaxAgentsForAutoTuning)
    return fail("accel-linear on more than 3000 agents needs explicit alpha and beta");
  return true;
}

namespace {

// What the kernel reads besides x and z, built once per Solve: 1/a, the masks, which edges
// ever carry flux.
struct KernelInputs {
  std::vector<double> inv_a, mask;
  std::vector<unsigned char> edge_live;

  KernelInputs(const Problem& problem, const Graph& graph) : inv_a(problem.agents()) {
    for (int i = 0; i < problem.agents(); ++i) inv_a[i] = 1.0 / problem.a[i];
    if (!problem.active.empty()) mask.assign(problem.active.begin(), problem.active.end());
    edge_live.assign(graph.edges.size(), 1);
    if (mask.empty()) return;
    for (size_t e = 0; e < graph.edges.size(); ++e) {
      bool any = false;
      for (int t = 0; t < problem.slots && !any; ++t)
        any = problem.IsActive(graph.edges[e].i, t) && problem.IsActive(graph.edges[e].j, t);
      edge_live[e] = any;
    }
  }
  KernelContext Context(const Graph& graph, const EdgeSchedule& schedule, const NoiseModel& noise,
                        int slots) const {
    return {&graph, &schedule, &noise, inv_a.data(), mask.empty() ? nullptr : mask.data(),
            edge_live.data(), slots};
  }
};

// The result after k iterations: x(k), or for a drift stop the last clean iterate x(k − 1).
void FinishSummary(const Problem& problem, int64_t k, const ResolvedStep& step, AgentMatrix x,
                   AgentMatrix x_before, AllocationSummary* summary) {
  summary->iterations = k;
  summary->time = step.Time(k);
  if (summary->criterion == TerminationCriterion::kFeasibilityDrift) {
    summary->x = std::move(x_before);
  } else {
    summary->result_iteration = k;
    summary->x = std::move(x);
  }
  summary->cost = TotalCost(problem, summary->x);
  AgentMatrix z_final;
  ScaledGradients(problem, summary->x, &z_final);
  summary->final_spread = GradientSpread(problem, z_final);
  if (summary->x.allFinite())
    summary->max_balance_error =
        std::max(summary->max_balance_error, BalanceErrorRel(problem, summary->x));
}

}  // namespace

AllocationSummary AllocationSolver::Solve(const AgentMatrix& x0,
                                          const IterationObserver& observer) const {
  const int n = problem_.agents(), T = problem_.slots;
  const ResolvedStep step = ResolveStep(dynamics_, problem_, graph_);
  AllocationSummary summary;
  summary.dynamics = dynamics_.kind, summary.mode = dynamics_.mode;
  summary.epsilon_bound = EpsilonBound(problem_, graph_, step.dt);
  summary.alpha = step.alpha, summary.beta = step.beta;

  const KernelInputs kernel(problem_, graph_);
  const KernelContext ctx = kernel.Context(graph_, schedule_, noise_, T);
  const bool adaptive_sign = dynamics_.kind == DynamicsKind::kAdaptiveSign;
  const bool heavy_ball = dynamics_.kind == DynamicsKind::kAccelLinear;
  AdaptiveStepState adaptive;
  if (adaptive_sign) adaptive.Reset(graph_.edges.size(), T, step.dt, dynamics_.mode == Accounting::kNode);

  SpreadConsensus consensus(problem_, SpreadWindow(termination_, schedule_, graph_));

  AgentMatrix x = x0, x_prev = x0, x_before, z(n, T), momentum(heavy_ball ? n : 0, T);
  const bool drift_on = termination_.drift_tolerance > 0.0;
  const double balance0 = BalanceErrorRel(problem_, x0);
  summary.max_balance_error = balance0;
  EnergyMultipliers multipliers = StartMultipliers(problem_, multipliers0_);
  const int every = dynamics_.multiplier_every;
  int64_t k = 0;
  for (;; ++k) {
    if (MultiplierUpdateDue(every, k))
      UpdateEnergyMultipliers(problem_, x, dynamics_.multiplier_weight, &multipliers);
    ScaledGradients(problem_, x, &z, every > 0 ? &multipliers : nullptr, dynamics_.multiplier_weight);
    const double time = step.Time(k);
    if (observer) observer(IterationView{k, time, x, z});

    TerminationInputs in;
    in.iteration = k;
    in.time = time;
    in.finite = AllFinite(x);
    in.balance0 = balance0;
    const bool monitor = in.finite && (drift_on || (monitor_every_ > 0 && k % monitor_every_ == 0));
    in.balance = monitor ? BalanceErrorRel(problem_, x) : balance0;
    if (termination_.spread_tolerance > 0.0 && in.finite) {
      double estimate = 0.0;
      if (consensus.Update(k, z, graph_, schedule_, &estimate)) in.spread_estimate = estimate;
    }
    if (const auto stop = CheckTermination(termination_, in)) {
      summary.criterion = *stop;
      if (*stop == TerminationCriterion::kFeasibilityDrift) summary.result_iteration = k - 1;
      break;
    }
    if (monitor) summary.max_balance_error = std::max(summary.max_balance_error, in.balance);

    if (drift_on) x_before = x;
    if (heavy_ball) TakeMomentum(step.beta, x.data(), x_prev.data(), momentum.data(), x.size());
    ApplyFluxes(ctx, dynamics_, step, k, z, &x, adaptive_sign ? &adaptive : nullptr);
    if (heavy_ball) AddMomentum(momentum.data(), x.data(), x.size());
  }

  FinishSummary(problem_, k, step, std::move(x), std::move(x_before), &summary);
  summary.multipliers = std::move(multipliers);
  return summary;
}

}  // namespace pevsched
