# The default fleet (docs/design.md §3, §6): 40 charging stations on one feeder, one MPC horizon of
# T = 96 slots of 15 min. Paths are relative to this file. docs/config.md "config/fleet.yaml keys"
# documents every key.
fleet:
  id: 1
  stations: 40
  horizon: 64                 # k: the horizon starts at 16:00 and covers the evening peak
  slots: 96                   # T
  start: "2023-06-05T00:00"   # local time (Amsterdam) of absolute slot 0, a Monday
  seed: 7                     # master seed; graph, noise and sampling seeds derive from it
  sessions_file: data/default_sessions.csv   # written by tools/pev-scenario from `sessions:`
  # A day (tools/run_day.sh) starts each horizon from the previous plan shifted by one slot. On
  # the default day that start was already within 1e-3 of F* in 27 of 29 horizons, and the one
  # with an arrival needed 578 iterations: 600 instead of 3000 for warm-started horizons (a
  # whole day then ended 86 of 96 horizons within 1e-3 of F*, all but one within 1e-2).
  warm_start: true
  # 300 since 2026-12-22: a warm horizon without an arrival drifts away from F* the longer it
  # runs (noise floor, docs/day.md "Warm horizons that converge"): with 1500 for arrivals, 300
  # gave the default weekday a worst gap of 1.06e-2 instead of 1.37e-2 at 600, the same fully
  # served share (72.3 %) and cost (97.94), in 68 126 iterations instead of 77 726.
  warm_max_iterations: 300
  # An EV that arrived since the last plan gets 1500: with c = 4 below, the default weekday
  # fully serves 72.3 % instead of 69.2 % at cost 97.93 instead of 98.95 (MPC 97.34), its worst
  # horizon 1.37e-2 instead of 2.24e-2 (docs/day.md "Warm horizons that converge").
  arrival_max_iterations: 1500
  # What a horizon knows: plugged_in (the EVs plugged in at k, with their declared departure
  # and energy, as an operator knows) or known (every session overlapping the horizon).
  arrivals: plugged_in

data:
  dir: data

# Every station; a list is cycled over the stations (station i takes entry i mod length).
station:
  p_max_kw: 11                # charger rating; the EV's own AC limit also applies
  eta: 0.95
  gamma: 0.002                # battery wear, per kW^2 and slot
  # Firm targets, one per session: u(e) = v|e| + w e^2 on e = requested - delivered by
  # departure. v is above every shipped tariff per stored kWh (the highest, SCE TOU-EV-8's
  # 0.496 $/kWh, is 0.52 per stored kWh), so the optimum fills every EV the feeder allows; the
  # same v on e < 0 stops over-delivery unless a price falls below -v*eta (NL 2023: >= -0.08).
  unserved_eur_per_kwh: 1.0   # v, value of unserved energy (EUR per kWh stored)
  # When the feeder cannot fill everyone, the sessions that leave first are worth more:
  # v_j = v*(1 + rho*(W - to_j)_+/W) for a session leaving to_j slots from now, and a small w
  # spreads only what is left. W = 8 slots (2 h) and rho = 8 make two sessions leaving one slot
  # apart differ by v*rho/W = 1 EUR/kWh, twice the widest tariff spread, so the one leaving
  # first is filled first whatever its station's tariff; sessions leaving later than W all
  # weigh v, and price decides among them. On the default weekday this fully serves 86.2 % of
  # the departed sessions at 104.9 EUR, against 78.5 % at 97.6 with the gentle rho 4 over the
  # whole horizon (departure_priority_slots 0), and EDF's 84.6 % at 110.4 (docs/day.md
  # "A ranking window").
  departure_priority: 8         # rho
  departure_priority_slots: 8   # W, slots; 0: the whole horizon
  energy_weight: 0.01         # w, per kWh^2
  # The box 0 <= x <= p_max held exactly (Ipopt's bounds; the dynamics' multipliers on a squared
  # hinge of weight penalty_weight). The soft squared_hinge let x* sit up to 0.12 kW over p_max,
  # which the commit clipped away: on the default weekday the centralised MPC fully served 70.8 %
  # of the departed sessions with it and 81.5 % exact, at the same cost (docs/day.md "Exact limits").
  penalty: exact
  penalty_weight: 10
  tariff: [nl_day_ahead, sce_tou_ev_4, sce_tou_ev_8, pge_a10]

grid:
  mode: capacity              # P is a cap; unused headroom s >= 0 is free
  # eps must keep 2*eps*P far below price*slot_h (~0.02), or idle headroom would pay stations
  # to draw power; 1e-6 gives 2*eps*P ~ 2e-4.
  quadratic: 1.0e-6           # eps
  # Overload penalty. 1 keeps the hub (40 links) from chattering into it: s* >= -0.5 kW.
  sigma_g: 1
  # No slot planned over P(t): s >= 0 held exactly (Ipopt's bound; the grid agent's multipliers on
  # sigma_g's hinge). The soft cap planned up to 0.5 kW over P in congested slots, and the commit
  # scaled every station of the slot down, leaving EVs 1-2 % short; and the offline optimum drew
  # 6 kW·slot over P on the default weekday. soft keeps the old penalty.
  cap: exact
  transformer_kw: 150         # unconstrained evening peak is ~196 kW (houses ~96 + EVs ~99)
  households: 25

# pev-scenario's sampler (the shipped sessions_file was drawn with these).
sessions:
  seed: 42
  days: 1
  charger_kind: private
  arrivals_per_day: 2
  stay_model: time_of_stay_given_arrival_hour

# auto: Erdős–Rényi p up to 100 stations (the default 40: mean degree ~8), random regular of
# this degree above, so a large fleet's deliveries per iteration grow as n, not n² (docs/design.md §2.7).
network:
  topology: auto
  p: 0.2
  degree: 8
  weights: uniform
  weight: 1.0
  hub_weight: 1.0             # the grid agent's link to every station

noise:
  kind: gaussian
  std: 0.01                   # on every received gradient

# adaptive-sign since 2026-12-22: the sign dynamics with a step per edge and slot that grows
# (x1.2) while its sign repeats and shrinks (x0.8) on a flip (docs/design.md §2), so the
# chattering under noise dies out near F* instead of sitting at a floor set by dt. On the
# default weekday (pev-sim --day 0:95, docs/day.md "Warm horizons that converge") against
# accel-sign at the same dt and budgets: worst committed gap 1.06e-2 -> 5.4e-3, median
# 5.0e-4 -> 6.6e-5, horizons over 2e-3 16 -> 2, fully served 72.3 -> 78.5 % (MPC 81.5 %), cost
# 97.94 -> 97.56 (MPC 97.34); the cold evening 55.6 -> 70.4 % (= its MPC). Keep
# step_grow * step_shrink < 1: at 1.3 * 0.8 a warm horizon diverged (gap 5.05). The paper's
# accel-sign stays one line away (`dynamics: accel-sign` with `mu2_clip: 4`).
dynamics:
  dynamics: adaptive-sign
  mode: edge
  dt: 0.003                   # adaptive-sign's first step
  step_shrink: 0.8
  # Each station moves its per-session multipliers every 20 iterations (method of multipliers
  # on the firm targets, weight c; 0 would run on the kinked subgradient, which stalls).
  multiplier_every: 20
  # c = 4 instead of 1: on the default weekday (pev-sim --day 0:95) the median committed gap
  # 7.3e-4 -> 4.6e-4, horizons over 2e-3 25 -> 18, fully served 67.7 -> 69.2 % (docs/day.md
  # "Warm horizons that converge"); horizon 64 alone oscillates within 2e-4..1.6e-3 of F* with
  # either c over 3000 iterations. c = 8 lowers the median further (2.1e-4) but its worst
  # horizon doubles (3.7e-2).
  multiplier_weight: 4.0      # c, per kWh^2

termination:
  max_iterations: 3000

lcm:
  url: "udpm://239.255.76.67:7667?ttl=0"
  channel_prefix: PEV_
