#!/usr/bin/env bash
# One horizon of a large fleet on this host (prints figures; not a test): n stations as real
# processes (tools/run_horizon.sh), sessions sampled for n, on a bounded-degree graph, and what
# came of it: how many processes exited with each code, the stations left out, whether the plan
# committed balanced, its relative gap to F*, the grid's iterations per second and wall time.
#   tools/bench/fleet_scale.sh [N] [ITERATIONS] [TOPOLOGY] [DEGREE]
# Defaults: N = 200, ITERATIONS = 1000, TOPOLOGY = random_regular, DEGREE = 6. PEV_BENCH_SETS
# adds --set flags (e.g. PEV_BENCH_SETS="network.p=0.2" with TOPOLOGY erdos_renyi);
# PEV_BENCH_KEEP=DIR keeps the run's output there (summary, every process's stats and log).
set -uo pipefail
source "$(dirname "$0")/../lib/usage.sh"
usage_positional fleet_scale "$@"
here="$(cd "$(dirname "$0")/../.." && pwd)"
n="${1:-200}"; iterations="${2:-1000}"; topology="${3:-random_regular}"; degree="${4:-6}"
work="${PEV_BENCH_KEEP:-$(mktemp -d)}"; mkdir -p "$work"
sets=(--set fleet.stations="$n" --set 'fleet.sessions_file=""' --set termination.max_iterations="$iterations"
      --set network.topology="$topology")
[ "$topology" = random_regular ] && sets+=(--set network.degree="$degree")
for s in ${PEV_BENCH_SETS:-}; do sets+=(--set "$s"); done
echo "fleet_scale: n=$n iterations=$iterations topology=$topology degree=$degree load=$(cut -d' ' -f1-3 /proc/loadavg)"
"$here/tools/run_horizon.sh" --out "$work/fleet" --port 31000 --timeout-s 3600 --no-plots "${sets[@]}" > "$work/run.txt" 2>&1
echo "fleet_scale: launcher exit $?; load after $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$work/fleet" <<'PY'
import collections, json, sys
out = sys.argv[1]
s = json.load(open(f"{out}/summary.json"))
codes = collections.Counter(s["exit_codes"][k] for k in s["exit_codes"] if k.startswith("station_"))
silent = 0
for k in s["exit_codes"]:
    if not k.startswith("station_"): continue
    try:
        st = json.load(open(f"{out}/{k}.json"))
        silent += st.get("termination") == "grid_silent"
    except (OSError, ValueError):
        pass
print(f"stations by exit code: {dict(sorted(codes.items()))}; grid {s['exit_codes'].get('grid')}, "
      f"benchmark {s['exit_codes'].get('benchmark')}; grid_silent {silent}")
print(f"committed {s['committed']} ({s['reason'][:100]}), balance {s['balance_error_max']}, "
      f"relative gap {s['relative_gap']}, missing {len(s['missing_stations'] or [])}")
no_plan = [k for k in s["exit_codes"] if k.startswith("station_") and s["exit_codes"][k] == 4]
for k in no_plan[:3]:
    st = json.load(open(f"{out}/{k}.json"))
    print(f"  {k}: exit 4, plan_received {st.get('plan_received')}, termination {st.get('termination')}, "
          f"iterations {st.get('iterations')}, stalls {st.get('stalls')}")
print(f"iterations {s['iterations']}, it/s {s['iterations_per_s']}, negotiate {s['negotiate_s']:.1f} s, "
      f"wall {s['wall_s']:.1f} s, Ipopt {s['ipopt_solve_s']} s, timed-out rounds {s['timed_out_rounds']}, "
      f"repeats {s['repeats_sent']}, to 1e-2 {s['seconds_to_relative_gap'].get('1e-02')} s")
PY
[ -n "${PEV_BENCH_KEEP:-}" ] || rm -rf "$work"
