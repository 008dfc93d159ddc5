# The paper's Fig. 1 (docs/design.md §2.8): n = 40, Erdős–Rényi p = 0.2, b = 2500, a_i = 1,
# f_i = g_i x^2 + c_i x + h(x - 100) + h(20 - x), g_i in (0, 0.05], c_i in (0, 5], no noise.
# This file is also pev-sim's embedded default.
seed: 2024
problem:
  family: quadratic_box
  agents: 40
  slots: 1
  b: 2500
  a: 1.0
  g: {min: 0.0, max: 0.05}
  c: {min: 0.0, max: 5.0}
  x_min: 20
  x_max: 100
  penalty: hinge
  penalty_weight: 1.0
# auto: Erdős–Rényi p = 0.2 up to 100 agents (exactly the paper's graph at 40), random regular of
# `degree` above, so a sweep to large n keeps a bounded degree (docs/design.md §2.7).
network:
  topology: auto
  p: 0.2
  degree: 8
  weights: uniform
  weight: 1.0
noise:
  kind: none
termination:
  max_iterations: 4000
# dt per dynamics picked from a sweep (see docs/pev-sim.md "Reproducing the paper"). accel-linear uses
# an explicit alpha: the spectrum-optimal alpha (~3.3 here, since some g_i are tiny) locks into a
# limit cycle at the hinge kinks.
runs:
  - {dynamics: sign, mode: node, dt: 0.1}
  - {dynamics: accel-sign, mode: node, dt: 0.1, mu1: 0.4, mu2: 2.0, mu2_clip: 1.0}
  - {dynamics: linear, mode: node, dt: 0.2}
  - {dynamics: accel-linear, mode: node, dt: 0.5, alpha: 0.5}
  - {dynamics: finite-time, mode: node, dt: 0.2, mu: 0.5}
  - {dynamics: saturated, mode: node, dt: 0.2, kappa: 1.0}
