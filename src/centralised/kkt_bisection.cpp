#include "centralised/kkt_bisection.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>
#include <variant>
#include <vector>

namespace pevsched {
namespace {

// The agents active in one slot, with their costs unpacked.
struct SlotAgents {
  std::vector<int> index;
  std::vector<const QuadraticBoxCost*> cost;
  std::vector<double> a;
};

SlotAgents CollectSlot(const Problem& problem, int t) {
  SlotAgents s;
  for (int i = 0; i < problem.agents(); ++i) {
    if (!problem.IsActive(i, t)) continue;
    s.index.push_back(i);
    s.cost.push_back(&std::get<QuadraticBoxCost>(problem.costs[i]));
    s.a.push_back(problem.a[i]);
  }
  return s;
}

// Σ a_i x_i(λ) − b, non-decreasing in λ.
double Residual(const SlotAgents& s, double b, double lambda) {
  double sum = -b;
  for (size_t k = 0; k < s.a.size(); ++k)
    sum += s.a[k] * QuadraticBoxResponse(*s.cost[k], s.a[k], lambda);
  return sum;
}

// Doubles a bracket [lo, hi] until the residual changes sign across it. Every response is
// affine in λ for |λ| large, so this ends after a few dozen steps.
std::pair<double, double> Bracket(const SlotAgents& s, double b) {
  double lo = -1.0, hi = 1.0;
  for (double width = 2.0; Residual(s, b, lo) > 0.0 && std::isfinite(lo); width *= 2.0) lo -= width;
  for (double width = 2.0; Residual(s, b, hi) < 0.0 && std::isfinite(hi); width *= 2.0) hi += width;
  return {lo, hi};
}

struct SlotResult {
  double lambda = 0.0;
  int iterations = 0;
};

SlotResult BisectSlot(const SlotAgents& s, double b, int max_iterations) {
  auto [lo, hi] = Bracket(s, b);
  SlotResult r;
  for (; r.iterations < max_iterations; ++r.iterations) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;  // adjacent doubles: machine precision reached
    const double res = Residual(s, b, mid);
    if (res == 0.0) {
      lo = hi = mid;
      break;
    }
    (res < 0.0 ? lo : hi) = mid;
  }
  r.lambda = std::abs(Residual(s, b, lo)) <= std::abs(Residual(s, b, hi)) ? lo : hi;
  return r;
}

bool CheckSupported(const Problem& problem, KktBisectionSolution* out) {
  std::string error;
  if (!problem.IsValid(&error)) {
    out->status = KktBisectionStatus::kInvalidProblem;
    out->message = error;
    return false;
  }
  for (int i = 0; i < problem.agents(); ++i) {
    const auto* q = std::get_if<QuadraticBoxCost>(&problem.costs[i]);
    if (q == nullptr) {
      out->status = KktBisectionStatus::kUnsupportedCost;
      out->message = "agent " + std::to_string(i) + " is not a quadratic_box cost";
      return false;
    }
    if (!(q->penalty.weight >= 0.0)) {
      out->status = KktBisectionStatus::kInvalidProblem;
      out->message = "agent " + std::to_string(i) + ": penalty weight must be >= 0";
      return false;
    }
  }
  return true;
}

}  // namespace

bool KktBisectionOptions::IsValid(std::string* error) const {
  if (max_iterations >= 1) return true;
  if (error) *error = "max_iterations must be >= 1";
  return false;
}

const char* ToString(KktBisectionStatus status) {
  switch (status) {
    case KktBisectionStatus::kSolved: return "solved";
    case KktBisectionStatus::kInvalidProblem: return "invalid_problem";
    case KktBisectionStatus::kUnsupportedCost: return "unsupported_cost";
    case KktBisectionStatus::kInfeasible: return "infeasible";
    case KktBisectionStatus::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

std::string KktBisectionSolution::BriefReport() const {
  std::ostringstream os;
  os.precision(12);
  os << "KKT bisection: " << ToString(status) << ", F* = " << f << ", " << iterations
     << " iterations (slowest slot)";
  if (!message.empty()) os << " (" << message << ")";
  return os.str();
}

double QuadraticBoxResponse(const QuadraticBoxCost& c, double a, double lambda) {
  // Stationarity 2 g x + c + h'(x − x_max) − h'(x_min − x) ∋ μ, with μ = λ a.
  const double mu = lambda * a;
  const double inside = (mu - c.c) / (2.0 * c.g);  // the answer if no penalty is active
  const double sigma = c.penalty.weight;
  if (c.penalty.kind == PenaltyKind::kHinge) {
    // Below x_min the slope drops by σ, so x stays on x_min until μ clears the jump.
    if (inside <= c.x_min) return std::min(c.x_min, (mu - c.c + sigma) / (2.0 * c.g));
    if (inside >= c.x_max) return std::max(c.x_max, (mu - c.c - sigma) / (2.0 * c.g));
    return inside;
  }
  // Squared hinge: outside the box the curvature rises from 2g to 2g + 2σ.
  if (inside < c.x_min) return (mu - c.c + 2.0 * sigma * c.x_min) / (2.0 * c.g + 2.0 * sigma);
  if (inside > c.x_max) return (mu - c.c + 2.0 * sigma * c.x_max) / (2.0 * c.g + 2.0 * sigma);
  return inside;
}

KktBisectionSolution SolveKktBisection(const Problem& problem, const KktBisectionOptions& options) {
  KktBisectionSolution out;
  if (std::string error; !options.IsValid(&error)) {
    out.status = KktBisectionStatus::kInvalidOptions;
    out.message = error;
    return out;
  }
  if (!CheckSupported(problem, &out)) return out;
  out.x = AgentMatrix::Zero(problem.agents(), problem.slots);
  out.lambda = Eigen::VectorXd::Zero(problem.slots);
  for (int t = 0; t < problem.slots; ++t) {
    const SlotAgents s = CollectSlot(problem, t);
    if (s.index.empty()) {
      if (problem.b[t] == 0.0) continue;
      out.status = KktBisectionStatus::kInfeasible;
      out.message = "slot " + std::to_string(t) + ": no agent is active but b(t) != 0";
      return out;
    }
    const SlotResult r = BisectSlot(s, problem.b[t], options.max_iterations);
    out.lambda[t] = r.lambda;
    out.iterations = std::max(out.iterations, r.iterations);
    for (size_t k = 0; k < s.index.size(); ++k)
      out.x(s.index[k], t) = QuadraticBoxResponse(*s.cost[k], s.a[k], r.lambda);
  }
  out.f = TotalCost(problem, out.x);
  out.status = KktBisectionStatus::kSolved;
  return out;
}

}  // namespace pevsched
