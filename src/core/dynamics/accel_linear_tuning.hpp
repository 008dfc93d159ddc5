#pragma once
// Ghadimi–Johansson–Shames heavy-ball constants from the spectrum of L·D, where L is the
// weighted Laplacian and D = diag(f_i''/a_i^2) the curvature in the variables y_i = a_i x_i.
#include "core/graph/graph.hpp"
#include "core/problem/problem.hpp"

namespace pevsched {

struct HeavyBallTuning {
  double lambda_min = 0.0;  // smallest non-zero eigenvalue
  double lambda_max = 0.0;
  double alpha = 0.0;       // 4 / (sqrt(lmax) + sqrt(lmin))^2
  double beta = 0.0;        // ((sqrt(lmax) - sqrt(lmin)) / (sqrt(lmax) + sqrt(lmin)))^2
};

HeavyBallTuning TuneHeavyBall(const Problem& problem, const Graph& graph);

}  // namespace pevsched
