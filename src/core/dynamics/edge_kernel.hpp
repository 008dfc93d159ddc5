#pragma once
// The inner loop: one synchronous round of fluxes over the active edges, slot by slot. Agent
// rows are contiguous, so each edge streams two rows of z and two rows of x. No allocation.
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

// Adds −dt·W_ij·ψ(Δ_ij)/a_i to x_i for every active edge and slot. In edge accounting the owner
// i's view fixes one flux q that both ends apply; in node accounting each end uses its own view.
template <class Psi, bool kEdgeMode, bool kNoisy, bool kMasked>
void ApplyEdgeFluxes(const KernelContext& ctx, const Psi& psi, double dt, int64_t k,
                     const AgentMatrix& z, AgentMatrix* x) {
  const int T = ctx.slots;
  const auto& edges = ctx.graph->edges;
  const bool all_live = ctx.schedule->IsStatic();
  for (size_t e = 0; e < edges.size(); ++e) {
    if (!ctx.edge_live[e]) continue;
    if (!all_live && !ctx.schedule->IsActive(static_cast<int>(e), k)) continue;
    const int i = edges[e].i, j = edges[e].j;
    const double wdt = edges[e].w * dt;
    const double* zi = z.row(i).data();
    const double* zj = z.row(j).data();
    double* xi = x->row(i).data();
    double* xj = x->row(j).data();
    const double ai = ctx.inv_a[i], aj = ctx.inv_a[j];
    const double* mi = kMasked ? ctx.active + static_cast<size_t>(i) * T : nullptr;
    const double* mj = kMasked ? ctx.active + static_cast<size_t>(j) * T : nullptr;
    for (int t = 0; t < T; ++t) {
      const double m = kMasked ? mi[t] * mj[t] : 1.0;
      const double u = zi[t] - zj[t];
      if constexpr (kEdgeMode) {
        const double nu = kNoisy ? ctx.noise->Draw(i, j, k, t) : 0.0;
        const double q = m * wdt * psi(u + nu);
        xi[t] -= q * ai;
        xj[t] += q * aj;
      } else {
        const double nu_i = kNoisy ? ctx.noise->Draw(i, j, k, t) : 0.0;
        const double nu_j = kNoisy ? ctx.noise->Draw(j, i, k, t) : 0.0;
        xi[t] -= m * wdt * psi(u + nu_i) * ai;
        xj[t] -= m * wdt * psi(-u + nu_j) * aj;
      }
    }
  }
}

}  // namespace pevsched
