#include "core/dynamics/accel_linear_tuning.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace pevsched {
namespace {

// Symmetric form S = D^{1/2} L D^{1/2}, whose spectrum equals that of L·D.
Eigen::MatrixXd SymmetricScaledLaplacian(const Problem& problem, const Graph& graph) {
  const int n = graph.nodes;
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i)
    d[i] = std::sqrt(CostCurvature(problem.costs[i]) / (problem.a[i] * problem.a[i]));
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(n, n);
  for (const Edge& e : graph.edges) {
    s(e.i, e.i) += e.w * d[e.i] * d[e.i];
    s(e.j, e.j) += e.w * d[e.j] * d[e.j];
    s(e.i, e.j) -= e.w * d[e.i] * d[e.j];
    s(e.j, e.i) -= e.w * d[e.i] * d[e.j];
  }
  return s;
}

}  // namespace

HeavyBallTuning TuneHeavyBall(const Problem& problem, const Graph& graph) {
  HeavyBallTuning tuning;
  const Eigen::VectorXd ev =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(SymmetricScaledLaplacian(problem, graph),
                                                     Eigen::EigenvaluesOnly)
          .eigenvalues();
  // One zero eigenvalue per connected component; the smallest above round-off is λmin.
  const double tiny = 1e-9 * std::max(ev.maxCoeff(), 1e-300);
  tuning.lambda_max = ev.maxCoeff();
  tuning.lambda_min = tuning.lambda_max;
  for (int k = 0; k < ev.size(); ++k)
    if (ev[k] > tiny) tuning.lambda_min = std::min(tuning.lambda_min, ev[k]);
  const double smax = std::sqrt(tuning.lambda_max), smin = std::sqrt(tuning.lambda_min);
  tuning.alpha = 4.0 / ((smax + smin) * (smax + smin));
  tuning.beta = std::pow((smax - smin) / (smax + smin), 2);
  return tuning;
}

}  // namespace pevsched
