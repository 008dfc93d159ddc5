#pragma once
// The local update rule (docs/design.md §2.1, §2.4), written once: what one holder of edge
// (i, j) in iteration k does to its row, slot by slot, from the two z rows, the two
// participation masks, its noise stream, W_ij × the step and, for adaptive-sign, its step
// state. The simulator's edge loop (edge_kernel.hpp) and a fleet agent (agent_dynamics.hpp)
// both call UpdateEdgeSide with the rule VisitRule picks, so they compute the same bits.
#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "core/dynamics/adaptive_step.hpp"
#include "core/dynamics/dynamics_options.hpp"
#include "core/dynamics/psi.hpp"
#include "core/dynamics/resolved_step.hpp"
#include "core/noise/noise_model.hpp"

namespace pevsched {

// Slots per batch of noise: a holder fills its draws for up to this many slots from its stream
// (the prefix hashed once per edge and iteration), then runs the flux loop over them.
inline constexpr int kNoiseBatch = 128;

// One holder's side of edge (i, j), i the owner (the lower index), in one iteration. The
// holder's view is Δ = z_i − z_j for the owner and −(z_i − z_j) for the other end, plus ν from
// `noise`, the stream of what the holder receives on this edge in this iteration.
struct EdgeSide {
  const double* zi = nullptr;  // the owner's z row
  const double* zj = nullptr;  // the other end's z row
  const double* mi = nullptr;  // 0/1 participation rows: read only when masked
  const double* mj = nullptr;
  NoiseModel::EdgeStream noise;
  double w = 0.0;                     // W_ij
  double* step = nullptr;             // adaptive-sign: the holder's step and last sign per
  signed char* last_sign = nullptr;   // slot (AdaptiveStepState); unread by the other rules
};

// The rules. Bind(side) fixes what is per edge; the bound rule's (m, Δ + ν, t, &q) gives the
// flux q of slot t, m = m_i·m_j saying both ends take part, or false when the slot is skipped.

// q = m·(W_ij·dt)·ψ(Δ + ν): every dynamics but accel-linear and adaptive-sign.
template <class Psi>
struct EulerFlux {
  Psi psi;
  double dt;
  struct Bound {
    const Psi& psi;
    double w_dt;
    bool operator()(double m, double view, int, double* q) const {
      *q = m * w_dt * psi(view);
      return true;
    }
  };
  Bound Bind(const EdgeSide& s) const { return {psi, s.w * dt}; }
};

// accel-linear: q = m·(W_ij·α)·(Δ + ν); the momentum is TakeMomentum/AddMomentum's.
struct HeavyBallFlux {
  double alpha;
  struct Bound {
    double w_alpha;
    bool operator()(double m, double view, int, double* q) const {
      *q = m * w_alpha * LinearPsi{}(view);
      return true;
    }
  };
  Bound Bind(const EdgeSide& s) const { return {s.w * alpha}; }
};

// adaptive-sign: q = W_ij·step·sgn(Δ + ν), the step moved by AdaptStep. An absent slot neither
// moves the state nor teaches the step anything.
struct AdaptiveFlux {
  const DynamicsOptions* dynamics;
  struct Bound {
    const DynamicsOptions& dynamics;
    double w;
    double* step;
    signed char* last_sign;
    bool operator()(double m, double view, int t, double* q) const {
      if (m == 0.0) return false;
      const double s = Sgn(view);
      *q = w * AdaptStep(dynamics, s, &step[t], &last_sign[t]) * s;
      return true;
    }
  };
  Bound Bind(const EdgeSide& s) const { return {*dynamics, s.w, s.step, s.last_sign}; }
};

// Calls f(rule) with the rule of `dynamics.kind` and the resolved constants.
template <class F>
void VisitRule(const DynamicsOptions& dynamics, const ResolvedStep& step, F&& f) {
  const DynamicsOptions& d = dynamics;
  switch (d.kind) {
    case DynamicsKind::kSign: return f(EulerFlux<SignPsi>{{}, step.dt});
    case DynamicsKind::kAccelSign:
      return f(EulerFlux<AccelSignPsi>{{d.mu1, d.mu2, d.mu2_clip}, step.dt});
    case DynamicsKind::kLinear: return f(EulerFlux<LinearPsi>{{}, step.dt});
    case DynamicsKind::kAccelLinear: return f(HeavyBallFlux{step.alpha});
    case DynamicsKind::kFiniteTime: return f(EulerFlux<FiniteTimePsi>{{d.mu}, step.dt});
    case DynamicsKind::kSaturated: return f(EulerFlux<SaturatedPsi>{{d.kappa}, step.dt});
    case DynamicsKind::kAdaptiveSign: return f(AdaptiveFlux{&d});
  }
}

// Calls f(std::bool_constant<a>{}, std::bool_constant<b>{}, std::bool_constant<c>{}): run-time
// flags become the template flags of the loops below.
template <class F>
void WithFlags(bool a, bool b, bool c, F&& f) {
  auto with = [](bool flag, auto&& g) {
    if (flag) g(std::true_type{});
    else g(std::false_type{});
  };
  with(a, [&](auto A) { with(b, [&](auto B) { with(c, [&](auto C) { f(A, B, C); }); }); });
}

// The holder's fluxes on one edge over all `slots`: apply(t, q) for every slot not skipped.
// kOwner: the holder is i. kNoisy: draw ν from side.noise. kMasked: read the mask rows.
template <bool kOwner, bool kNoisy, bool kMasked, class Rule, class Apply>
inline void UpdateEdgeSide(const Rule& rule, const EdgeSide& side, int slots, Apply&& apply) {
  const auto flux = rule.Bind(side);
  double nu[kNoisy ? kNoiseBatch : 1];
  for (int t0 = 0; t0 < slots; t0 += kNoiseBatch) {
    const int len = std::min(kNoiseBatch, slots - t0);
    if constexpr (kNoisy) side.noise.Fill(static_cast<uint32_t>(t0), len, nu);
    for (int c = 0; c < len; ++c) {
      const int t = t0 + c;
      const double m = kMasked ? side.mi[t] * side.mj[t] : 1.0;
      const double u = side.zi[t] - side.zj[t];
      const double view = kOwner ? u : -u;
      double q;
      if (flux(m, view + (kNoisy ? nu[c] : 0.0), t, &q)) apply(t, q);
    }
  }
}

// Where a holder's flux q goes (docs/design.md §2.4): a x −= q at the holder; in edge
// accounting the other end applies the owner's q as a_j x_j += q.
inline void ApplyFlux(bool at_holder, double q, double inv_a, double* x) {
  if (at_holder) *x -= q * inv_a;
  else *x += q * inv_a;
}

// accel-linear's heavy ball around the fluxes: before them momentum = β·(x(k) − x(k−1)) and
// x(k−1) becomes x(k); after them x(k+1) += momentum. Over `count` values of one or more rows.
inline void TakeMomentum(double beta, const double* x, double* x_prev, double* momentum, size_t count) {
  for (size_t c = 0; c < count; ++c) {
    momentum[c] = beta * (x[c] - x_prev[c]);
    x_prev[c] = x[c];
  }
}
inline void AddMomentum(const double* momentum, double* x, size_t count) {
  for (size_t c = 0; c < count; ++c) x[c] += momentum[c];
}

}  // namespace pevsched
