#pragma once
// The inner loop: one synchronous round of fluxes over the active edges, slot by slot. Agent
// rows are contiguous, so each edge streams two rows of z and two rows of x. No allocation.
#include <algorithm>
#include <cstdint>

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

// One flux of edge (i, j) in slot t: m·W_ij·step·ψ(Δ + ν), where m says both ends take part,
// Δ is the holder's view (z_i − z_j for i) and ν its noise. The kernel below and a fleet
// agent's per-edge loop both call this, so they compute the same bits.
template <class Psi>
inline double EdgeFlux(const Psi& psi, double w_step, double m, double view_plus_noise) {
  return m * w_step * psi(view_plus_noise);
}

// Slots per batch of noise: each edge fills its draws for up to this many slots from its
// stream (the prefix hashed once per edge and iteration), then runs the flux loop over them.
inline constexpr int kNoiseBatch = 128;

// Adds −dt·W_ij·ψ(Δ_ij)/a_i to x_i for every active edge and slot. In edge accounting the owner
// i's view fixes one flux q that both ends apply; in node accounting each end uses its own view.
// The noise on i's view of slot t is noise->Draw(i, j, k, t), taken from Stream(i, j, k).
template <class Psi, bool kEdgeMode, bool kNoisy, bool kMasked>
void ApplyEdgeFluxes(const KernelContext& ctx, const Psi& psi, double dt, int64_t k,
                     const AgentMatrix& z, AgentMatrix* x) {
  const int T = ctx.slots;
  const auto& edges = ctx.graph->edges;
  const bool all_live = ctx.schedule->IsStatic();
  double nu_i[kNoisy ? kNoiseBatch : 1];
  double nu_j[kNoisy && !kEdgeMode ? kNoiseBatch : 1];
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
    const double wdt = edges[e].w * dt;
    const double* zi = z.row(i).data();
    const double* zj = z.row(j).data();
    double* xi = x->row(i).data();
    double* xj = x->row(j).data();
    const double ai = ctx.inv_a[i], aj = ctx.inv_a[j];
    const double* mi = kMasked ? ctx.active + static_cast<size_t>(i) * T : nullptr;
    const double* mj = kMasked ? ctx.active + static_cast<size_t>(j) * T : nullptr;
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
        if (t % 8 == 0 || t == T - 1) {
          __builtin_prefetch(next_zi + t, 0);
          __builtin_prefetch(next_zj + t, 0);
          __builtin_prefetch(next_xi + t, 1);
          __builtin_prefetch(next_xj + t, 1);
        }
        const double m = kMasked ? mi[t] * mj[t] : 1.0;
        const double u = zi[t] - zj[t];
        if constexpr (kEdgeMode) {
          const double nu = kNoisy ? nu_i[c] : 0.0;
          const double q = EdgeFlux(psi, wdt, m, u + nu);
          xi[t] -= q * ai;
          xj[t] += q * aj;
        } else {
          const double nu_ij = kNoisy ? nu_i[c] : 0.0;
          const double nu_ji = kNoisy ? nu_j[c] : 0.0;
          xi[t] -= EdgeFlux(psi, wdt, m, u + nu_ij) * ai;
          xj[t] -= EdgeFlux(psi, wdt, m, -u + nu_ji) * aj;
        }
      }
    }
  }
}

}  // namespace pevsched
