#pragma once
// The simulator's inner loop: one synchronous round of fluxes over the active edges, each
// holder's side by the one rule UpdateEdgeSide (edge_update.hpp). Agent rows are contiguous, so
// each edge streams two rows of z and two rows of x. No allocation.
#include <cstdint>

#include "core/dynamics/adaptive_step.hpp"
#include "core/dynamics/edge_update.hpp"
#include "core/graph/edge_schedule.hpp"
#include "core/noise/noise_model.hpp"
#include "core/problem/problem.hpp"

namespace pevsched {

struct KernelContext {
  const Graph* graph;
  const EdgeSchedule* schedule;
  const NoiseModel* noise;
  const double* inv_a;         // 1/a_i
  const double* active;        // n x T 0/1 mask, or null when every agent is in every slot
  const unsigned char* edge_live;  // per edge: do its endpoints share any slot?
  int slots;
};

// Moves x by every active edge's fluxes in iteration k: a_i x_i −= q for the holder's own flux
// q. In edge accounting the owner i's view fixes the one flux that j applies as a_j x_j += q; in
// node accounting each end applies its own. The noise on i's view is Stream(i, j, k).
// `adaptive` is adaptive-sign's state (null for the other rules).
template <class Rule, bool kEdgeMode, bool kNoisy, bool kMasked>
void ApplyEdgeFluxes(const KernelContext& ctx, const Rule& rule, int64_t k, const AgentMatrix& z,
                     AgentMatrix* x, AdaptiveStepState* adaptive) {
  const int T = ctx.slots;
  const auto& edges = ctx.graph->edges;
  const bool all_live = ctx.schedule->IsStatic();
  for (size_t e = 0; e < edges.size(); ++e) {
    if (!ctx.edge_live[e]) continue;
    if (!all_live && !ctx.schedule->IsActive(static_cast<int>(e), k)) continue;
    const int i = edges[e].i, j = edges[e].j;
    // Edges come in (i, j) order, so the rows of j are scattered over memory: while this edge
    // runs, the next edge's rows are asked for one cache line (8 slots) at a time.
    const Edge& next = edges[e + 1 < edges.size() ? e + 1 : e];
    const double* next_zi = z.row(next.i).data();
    const double* next_zj = z.row(next.j).data();
    const double* next_xi = x->row(next.i).data();
    const double* next_xj = x->row(next.j).data();
    double* xi = x->row(i).data();
    double* xj = x->row(j).data();
    const double ai = ctx.inv_a[i], aj = ctx.inv_a[j];
    const size_t cells = e * static_cast<size_t>(T);
    EdgeSide side;
    side.zi = z.row(i).data();
    side.zj = z.row(j).data();
    if constexpr (kMasked) {
      side.mi = ctx.active + static_cast<size_t>(i) * T;
      side.mj = ctx.active + static_cast<size_t>(j) * T;
    }
    side.w = edges[e].w;
    if constexpr (kNoisy) side.noise = ctx.noise->Stream(i, j, static_cast<uint64_t>(k));
    if (adaptive) side.step = adaptive->step[0].data() + cells, side.last_sign = adaptive->last_sign[0].data() + cells;
    UpdateEdgeSide<true, kNoisy, kMasked>(rule, side, T, [&](int t, double q) {
      if (t % 8 == 0 || t == T - 1) {
        __builtin_prefetch(next_zi + t, 0);
        __builtin_prefetch(next_zj + t, 0);
        __builtin_prefetch(next_xi + t, 1);
        __builtin_prefetch(next_xj + t, 1);
      }
      ApplyFlux(true, q, ai, &xi[t]);
      if constexpr (kEdgeMode) ApplyFlux(false, q, aj, &xj[t]);
    });
    if constexpr (!kEdgeMode) {
      if constexpr (kNoisy) side.noise = ctx.noise->Stream(j, i, static_cast<uint64_t>(k));
      if (adaptive) side.step = adaptive->step[1].data() + cells, side.last_sign = adaptive->last_sign[1].data() + cells;
      UpdateEdgeSide<false, kNoisy, kMasked>(rule, side, T, [&](int t, double q) { ApplyFlux(true, q, aj, &xj[t]); });
    }
  }
}

}  // namespace pevsched
