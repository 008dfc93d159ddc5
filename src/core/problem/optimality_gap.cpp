#include "core/problem/optimality_gap.hpp"

#include <algorithm>
#include <cmath>

namespace pevsched {

double RelativeGap(double f, double f_star) {
  return (f - f_star) / std::max(std::fabs(f_star), kRelativeGapFloor);
}

bool WithinRelativeGap(double f, double f_star, double level) {
  return std::fabs(f - f_star) <= level * std::max(std::fabs(f_star), kRelativeGapFloor);
}

int64_t FirstIterationWithin(const std::vector<double>& cost_by_iteration, double f_star, double level) {
  for (size_t k = 0; k < cost_by_iteration.size(); ++k)
    if (WithinRelativeGap(cost_by_iteration[k], f_star, level)) return static_cast<int64_t>(k);
  return -1;
}

double XGapInf(const AgentMatrix& x, const std::vector<std::vector<double>>& x_star) {
  double gap = 0.0;
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (Eigen::Index t = 0; t < x.cols(); ++t) gap = std::max(gap, std::fabs(x(i, t) - x_star[i][t]));
  return gap;
}

double EpsilonBound(double dt, double min_a, double max_weighted_degree) {
  return dt / (2.0 * min_a) * max_weighted_degree;
}

}  // namespace pevsched
