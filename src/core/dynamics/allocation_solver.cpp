#include "core/dynamics/allocation_solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/dynamics/resolved_step.hpp"
#include "core/problem/optimality_gap.hpp"
#include "core/dynamics/adaptive_step.hpp"
#include "core/dynamics/edge_kernel.hpp"
#include "core/dynamics/psi.hpp"
#include "core/problem/energy_multipliers.hpp"
#include "core/termination/spread_consensus.hpp"

namespace pevsched {
namespace {

// Dense eigen-decomposition is O(n^3); beyond this, accel-linear needs explicit alpha and beta.
constexpr int kMaxAgentsForAutoTuning = 3000;

template <class Psi>
void DispatchFluxes(const KernelContext& ctx, const Psi& psi, Accounting mode, double dt,
                    int64_t k, const AgentMatrix& z, AgentMatrix* x) {
  const bool noisy = ctx.noise->enabled();
  const bool masked = ctx.active != nullptr;
  const bool edge = mode == Accounting::kEdge;
#define PEV_FLUX(E, N, M) ApplyEdgeFluxes<Psi, E, N, M>(ctx, psi, dt, k, z, x)
  if (edge) {
    if (noisy) masked ? PEV_FLUX(true, true, true) : PEV_FLUX(true, true, false);
    else masked ? PEV_FLUX(true, false, true) : PEV_FLUX(true, false, false);
  } else {
    if (noisy) masked ? PEV_FLUX(false, true, true) : PEV_FLUX(false, true, false);
    else masked ? PEV_FLUX(false, false, true) : PEV_FLUX(false, false, false);
  }
#undef PEV_FLUX
}

void DispatchAdaptive(const KernelContext& ctx, const DynamicsOptions& o, int64_t k,
                      const AgentMatrix& z, AgentMatrix* x, AdaptiveStepState* st) {
  const bool noisy = ctx.noise->enabled();
  const bool masked = ctx.active != nullptr;
#define PEV_ADAPT(E, N, M) ApplyAdaptiveFluxes<E, N, M>(ctx, o, k, z, x, st)
  if (o.mode == Accounting::kEdge) {
    if (noisy) masked ? PEV_ADAPT(true, true, true) : PEV_ADAPT(true, true, false);
    else masked ? PEV_ADAPT(true, false, true) : PEV_ADAPT(true, false, false);
  } else {
    if (noisy) masked ? PEV_ADAPT(false, true, true) : PEV_ADAPT(false, true, false);
    else masked ? PEV_ADAPT(false, false, true) : PEV_ADAPT(false, false, false);
  }
#undef PEV_ADAPT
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
                       in.termination) {}

bool AllocationSolver::IsValid(std::string* error) const {
  if (!problem_.IsValid(error) || !dynamics_.IsValid(error) || !termination_.IsValid(error) ||
      !noise_.options().IsValid(error))
    return false;
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (graph_.nodes != problem_.agents()) return fail("graph and problem disagree on n");
  if (dynamics_.kind == DynamicsKind::kAccelLinear &&
      (dynamics_.alpha <= 0.0 || dynamics_.beta < 0.0) &&
      problem_.agents() > kMaxAgentsForAutoTuning)
    return fail("accel-linear on more than 3000 agents needs explicit alpha and beta");
  return true;
}

AllocationSummary AllocationSolver::Solve(const AgentMatrix& x0,
                                          const IterationObserver& observer) const {
  const int n = problem_.agents(), T = problem_.slots;
  const DynamicsOptions& o = dynamics_;
  AllocationSummary summary;
  summary.dynamics = o.kind;
  summary.mode = o.mode;
  summary.epsilon_bound = EpsilonBound(problem_, graph_, o.dt);

  // Set-up, outside the loop: masks, 1/a, which edges ever carry flux.
  std::vector<double> inv_a(n), mask;
  for (int i = 0; i < n; ++i) inv_a[i] = 1.0 / problem_.a[i];
  if (!problem_.active.empty()) mask.assign(problem_.active.begin(), problem_.active.end());
  std::vector<unsigned char> edge_live(graph_.edges.size(), 1);
  if (!mask.empty())
    for (size_t e = 0; e < graph_.edges.size(); ++e) {
      bool any = false;
      for (int t = 0; t < T && !any; ++t)
        any = problem_.IsActive(graph_.edges[e].i, t) && problem_.IsActive(graph_.edges[e].j, t);
      edge_live[e] = any;
    }
  const KernelContext ctx{&graph_, &schedule_, &noise_, inv_a.data(),
                          mask.empty() ? nullptr : mask.data(), edge_live.data(), T};

  const ResolvedStep resolved = ResolveStep(o, problem_, graph_);
  const double step = resolved.step, beta = resolved.beta;
  if (o.kind == DynamicsKind::kAccelLinear) {
    summary.alpha = step;
    summary.beta = beta;
  }
  AdaptiveStepState adaptive;
  if (o.kind == DynamicsKind::kAdaptiveSign)
    adaptive.Reset(graph_.edges.size(), T, o.dt, o.mode == Accounting::kNode);

  SpreadConsensus consensus(problem_, SpreadWindow(termination_, schedule_, graph_));

  AgentMatrix x = x0, x_prev = x0, x_before, z(n, T), momentum;
  const bool drift_on = termination_.drift_tolerance > 0.0;
  const double balance0 = BalanceErrorRel(problem_, x0);
  summary.max_balance_error = balance0;
  EnergyMultipliers multipliers = ZeroEnergyMultipliers(problem_);
  int64_t k = 0;
  for (;; ++k) {
    if (MultiplierUpdateDue(o.multiplier_every, k))
      UpdateEnergyMultipliers(problem_, x, o.multiplier_weight, &multipliers);
    ScaledGradients(problem_, x, &z, o.multiplier_every > 0 ? &multipliers : nullptr, o.multiplier_weight);
    const double time = static_cast<double>(k) * o.dt;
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
    if (o.kind == DynamicsKind::kAccelLinear) momentum = beta * (x - x_prev);
    if (o.kind == DynamicsKind::kAccelLinear) x_prev = x;
    switch (o.kind) {
      case DynamicsKind::kSign: DispatchFluxes(ctx, SignPsi{}, o.mode, step, k, z, &x); break;
      case DynamicsKind::kAccelSign:
        DispatchFluxes(ctx, AccelSignPsi{o.mu1, o.mu2, o.mu2_clip}, o.mode, step, k, z, &x);
        break;
      case DynamicsKind::kLinear:
      case DynamicsKind::kAccelLinear:
        DispatchFluxes(ctx, LinearPsi{}, o.mode, step, k, z, &x);
        break;
      case DynamicsKind::kFiniteTime:
        DispatchFluxes(ctx, FiniteTimePsi{o.mu}, o.mode, step, k, z, &x);
        break;
      case DynamicsKind::kSaturated:
        DispatchFluxes(ctx, SaturatedPsi{o.kappa}, o.mode, step, k, z, &x);
        break;
      case DynamicsKind::kAdaptiveSign: DispatchAdaptive(ctx, o, k, z, &x, &adaptive); break;
    }
    if (o.kind == DynamicsKind::kAccelLinear) x += momentum;
  }

  summary.iterations = k;
  summary.time = static_cast<double>(k) * o.dt;
  if (summary.criterion == TerminationCriterion::kFeasibilityDrift) {
    summary.x = std::move(x_before);
  } else {
    summary.result_iteration = k;
    summary.x = std::move(x);
  }
  summary.cost = TotalCost(problem_, summary.x);
  AgentMatrix z_final;
  ScaledGradients(problem_, summary.x, &z_final);
  summary.final_spread = GradientSpread(problem_, z_final);
  if (summary.x.allFinite())
    summary.max_balance_error =
        std::max(summary.max_balance_error, BalanceErrorRel(problem_, summary.x));
  return summary;
}

}  // namespace pevsched
