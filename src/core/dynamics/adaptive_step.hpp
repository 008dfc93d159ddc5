#pragma once
// adaptive-sign: sgn(Δ) with an Rprop-style step per (edge, slot, holder). The step grows by
// `grow` while the sign repeats and shrinks by `shrink` on a flip, within [step_min, step_max].
// In edge accounting the owner holds the one step, so both ends apply the same flux and the
// balance stays exact; in node accounting each end adapts its own step from its own view.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/dynamics/dynamics_options.hpp"
#include "core/dynamics/edge_kernel.hpp"
#include "core/dynamics/psi.hpp"

namespace pevsched {

struct AdaptiveStepState {
  // [holder][edge * T + t]; holder 0 is the owner (i), holder 1 the other end (node mode).
  std::vector<double> step[2];
  std::vector<signed char> last_sign[2];

  void Reset(size_t edges, int slots, double initial, bool both_ends) {
    for (int h = 0; h < (both_ends ? 2 : 1); ++h) {
      step[h].assign(edges * slots, initial);
      last_sign[h].assign(edges * slots, 0);
    }
  }
};

// One step of the rule; returns the step to use now.
inline double AdaptStep(const DynamicsOptions& o, double sign, double* step, signed char* last) {
  const double agree = sign * (*last);
  if (agree > 0.0) *step = std::min(*step * o.step_grow, o.step_max);
  else if (agree < 0.0) *step = std::max(*step * o.step_shrink, o.step_min);
  *last = static_cast<signed char>(sign);
  return *step;
}

template <bool kEdgeMode, bool kNoisy, bool kMasked>
void ApplyAdaptiveFluxes(const KernelContext& ctx, const DynamicsOptions& o, int64_t k,
                         const AgentMatrix& z, AgentMatrix* x, AdaptiveStepState* st) {
  const int T = ctx.slots;
  const auto& edges = ctx.graph->edges;
  double nu_i[kNoisy ? kNoiseBatch : 1];
  double nu_j[kNoisy && !kEdgeMode ? kNoiseBatch : 1];
  for (size_t e = 0; e < edges.size(); ++e) {
    if (!ctx.edge_live[e] || !ctx.schedule->IsActive(static_cast<int>(e), k)) continue;
    const int i = edges[e].i, j = edges[e].j;
    const double w = edges[e].w;
    const double* zi = z.row(i).data();
    const double* zj = z.row(j).data();
    double* xi = x->row(i).data();
    double* xj = x->row(j).data();
    const size_t base = e * T;
    NoiseModel::EdgeStream stream_i, stream_j;
    if constexpr (kNoisy) {
      stream_i = ctx.noise->Stream(i, j, static_cast<uint64_t>(k));
      if constexpr (!kEdgeMode) stream_j = ctx.noise->Stream(j, i, static_cast<uint64_t>(k));
    }
    for (int t0 = 0; t0 < T; t0 += kNoiseBatch) {
      const int len = std::min(kNoiseBatch, T - t0);
      if constexpr (kNoisy) {
        stream_i.Fill(static_cast<uint32_t>(t0), len, nu_i);
        if constexpr (!kEdgeMode) stream_j.Fill(static_cast<uint32_t>(t0), len, nu_j);
      }
      for (int c = 0; c < len; ++c) {
        const int t = t0 + c;
        // An absent slot neither moves the state nor teaches the step anything.
        if (kMasked && ctx.active[static_cast<size_t>(i) * T + t] *
                               ctx.active[static_cast<size_t>(j) * T + t] == 0.0)
          continue;
        const double u = zi[t] - zj[t];
        const double nu_ij = kNoisy ? nu_i[c] : 0.0;
        const double s_i = Sgn(u + nu_ij);
        const double q_i =
            w * AdaptStep(o, s_i, &st->step[0][base + t], &st->last_sign[0][base + t]) * s_i;
        xi[t] -= q_i * ctx.inv_a[i];
        if constexpr (kEdgeMode) {
          xj[t] += q_i * ctx.inv_a[j];
        } else {
          const double nu_ji = kNoisy ? nu_j[c] : 0.0;
          const double s_j = Sgn(-u + nu_ji);
          const double q_j =
              w * AdaptStep(o, s_j, &st->step[1][base + t], &st->last_sign[1][base + t]) * s_j;
          xj[t] -= q_j * ctx.inv_a[j];
        }
      }
    }
  }
}

}  // namespace pevsched
