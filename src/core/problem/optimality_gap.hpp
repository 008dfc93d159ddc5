#pragma once
// How far a solution is from the optimum, in the figures every tool reports: pev-grid's summary
// (relative_gap, x_gap_inf_kw, their negotiated_* variants, seconds_/iterations_to_relative_gap,
// epsilon_bound) and pev-gap's offline analysis of a log compute them here, so the two agree by
// construction. Pure maths: no files, no messages.
#include <cstdint>
#include <vector>

#include "core/problem/problem.hpp"

namespace pevsched {

// |F*| below this is treated as this when scaling a gap.
inline constexpr double kRelativeGapFloor = 1e-12;

// (F - F*) / max(|F*|, kRelativeGapFloor).
double RelativeGap(double f, double f_star);

// |F - F*| <= level · max(|F*|, kRelativeGapFloor).
bool WithinRelativeGap(double f, double f_star, double level);

// The first k with cost_by_iteration[k] within `level` of F* (WithinRelativeGap), or -1.
int64_t FirstIterationWithin(const std::vector<double>& cost_by_iteration, double f_star, double level);

// max_{i,t} |x(i, t) - x_star[i][t]| over x's rows and columns; x_star must cover them
// (rows as a benchmark_t carries them).
double XGapInf(const AgentMatrix& x, const std::vector<std::vector<double>>& x_star);

// The paper's chattering bound ε ≤ dt / (2 · min_i a_i) · max_i Σ_j W_ij, from its three numbers
// (pev-gap has dt and the degree from the command line). With a Graph at hand it is core's
// EpsilonBound(problem, graph, dt) (core/dynamics/allocation_solver.hpp), the same arithmetic.
double EpsilonBound(double dt, double min_a, double max_weighted_degree);

}  // namespace pevsched
