#!/usr/bin/env bash
# Fleet wall-time benchmark (prints figures; not a test). For n = 10, 40, 80 stations on the
# default fleet config: the fleet's iterations per second and time to a relative gap of 1e-3,
# pev-sim's time on the identical instance, and Ipopt's solve time, as ratios from one run.
#   tools/bench/fleet_bench.sh [ITERATIONS]
set -uo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
bin="${PEV_BIN_DIR:-$here/build/bin}"
iterations="${1:-2000}"
work=$(mktemp -d)
printf '%-4s %10s %12s %14s %12s %12s %14s\n' n fleet_it/s fleet_1e-3_s sim_1e-3_s ipopt_s fleet/sim fleet/ipopt
port=7900
for n in 10 40 80; do
  sets=(--set fleet.stations=$n --set termination.max_iterations=$iterations)
  # 40 stations use the shipped sessions; other sizes sample theirs from the same seeds.
  [ "$n" = 40 ] || sets+=(--set 'fleet.sessions_file=""')
  "$here/tools/run_horizon.sh" --out "$work/fleet_$n" --port $port "${sets[@]}" > /dev/null 2>&1
  port=$((port + 1))
  /usr/bin/time -f %e -o "$work/sim_$n.time" "$bin/pev-sim" --config "$here/config/fleet.yaml" \
    --out "$work/sim_$n" --no-plots "${sets[@]}" > /dev/null 2>&1
  python3 - "$work" "$n" <<'PY'
import json, sys
work, n = sys.argv[1], sys.argv[2]
f = json.load(open(f"{work}/fleet_{n}/summary.json"))
s = json.load(open(f"{work}/sim_{n}/summary.json"))
run = s["runs"][0]
it = run["iterations_to_residual"].get("1e-03")
sim_total = float(open(f"{work}/sim_{n}.time").read().split()[-1])
# pev-sim's wall time per iteration, from its own run, times the iterations it needed.
sim_1e3 = run["wall_s"] * it / max(run["iterations"], 1) if it is not None else float("nan")
fleet_1e3 = (f.get("seconds_to_relative_gap") or {}).get("1e-03", float("nan"))
ipopt = s["ipopt_solve_s"]
print(f"{n:<4} {f.get('iterations_per_s') or float('nan'):10.1f} {fleet_1e3:12.2f} {sim_1e3:14.3f} "
      f"{ipopt:12.3f} {fleet_1e3 / sim_1e3 if sim_1e3 == sim_1e3 else float('nan'):12.0f} "
      f"{fleet_1e3 / ipopt:14.1f}")
PY
done
rm -rf "$work"
