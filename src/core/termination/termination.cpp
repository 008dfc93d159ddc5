#include "core/termination/termination.hpp"

#include <cmath>

namespace pevsched {

const char* ToString(TerminationCriterion c) {
  switch (c) {
    case TerminationCriterion::kIterationBudget: return "iteration_budget";
    case TerminationCriterion::kTimeBudget: return "time_budget";
    case TerminationCriterion::kGradientSpread: return "gradient_spread";
    case TerminationCriterion::kFeasibilityDrift: return "feasibility_drift";
    case TerminationCriterion::kDiverged: return "diverged";
  }
  return "?";
}

std::optional<TerminationCriterion> CheckTermination(const TerminationOptions& o,
                                                     const TerminationInputs& in) {
  if (!in.finite) return TerminationCriterion::kDiverged;
  if (o.drift_tolerance > 0.0 && in.iteration > 0 && in.balance - in.balance0 > o.drift_tolerance)
    return TerminationCriterion::kFeasibilityDrift;
  if (o.spread_tolerance > 0.0 && in.spread_estimate && *in.spread_estimate < o.spread_tolerance)
    return TerminationCriterion::kGradientSpread;
  if (in.iteration >= o.max_iterations) return TerminationCriterion::kIterationBudget;
  if (o.max_time > 0.0 && in.time >= o.max_time) return TerminationCriterion::kTimeBudget;
  return std::nullopt;
}

bool TerminationOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(max_time >= 0.0) || !std::isfinite(max_time)) return fail("max_time must be >= 0");
  if (!(spread_tolerance >= 0.0)) return fail("spread_tolerance must be >= 0");
  if (spread_window < 0) return fail("spread_window must be >= 0");
  if (!(drift_tolerance >= 0.0)) return fail("drift_tolerance must be >= 0");
  return true;
}

}  // namespace pevsched
