#!/usr/bin/env bash
# Runs one MPC horizon of the fleet as separate processes on the LCM bus: a recorder, the
# benchmark, the grid and one pev-station per station, each started from this shell. Waits for
# them (with a timeout), then writes OUT/summary.json (docs/fleet.md "Fleet (one horizon over LCM)").
#
#   tools/run_horizon.sh [--config FILE] [--horizon K] [--out DIR] [--state DIR] [--port P]
#                        [--timeout-s S] [--loss P] [--loss-seed S] [--round-timeout-ms MS]
#                        [--kill-station I|grid --kill-after-s T | --kill-when GLOB]
#                        [--pause-station I|grid --pause-after-s T --pause-for-s D]
#                        [--starve-in-turns D [--pause-after-s T]] [--no-plots] [--set key=value]...
#                        [--ttl N] [--netns-grid NS --netns-stations NS1,NS2,...] [--log lean|full]
#                        [--test-lie I:FACTOR]
# OUT/pids names the pid of each service once all are started.
# --starve-in-turns: T s after the start (default 1), freezes (SIGSTOP) the grid for D s, then
# each station in turn, then the grid again, one at a time (SIGCONT before the next); OUT/starved
# names, a line each, every process frozen and resumed while it ran (a fast horizon ends before
# the last turns).
# --log: the horizon's LCM log (recorded by pev-logger) is lean by default: every 20th iteration
# of the per-iteration traffic and the last 3 in full, everything else whole, which is all
# pev-gap needs (docs/logging.md "pev-logger"); full keeps every message.
# --netns-*: run the recorder, benchmark and grid in network namespace NS and station i in
# NS(i mod m), with `ip netns exec` (tools/netns_fleet.sh builds the namespaces).
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
source "$here/tools/lib/usage.sh"
source "$here/tools/lib/relay.sh"
bin="${PEV_BIN_DIR:-$here/build/bin}"
config="$here/config/fleet.yaml"; horizon=""; out="out/horizon"; state=""; port=7667
timeout_s=300; loss=""; loss_seed=""; round_ms=""; kill_station=""; kill_after=""; kill_when=""; sets=(); plots=1
ttl=0; netns_grid=""; netns_stations=(); log_mode=lean
pause_station=""; pause_after=""; pause_for=; starve_for=""
while [ $# -gt 0 ]; do
  case "$1" in
    --config) usage_value run_horizon $# "$1"; config="$2"; shift 2 ;;
    --horizon) usage_value run_horizon $# "$1"; horizon="$2"; shift 2 ;;
    --out) usage_value run_horizon $# "$1"; out="$2"; shift 2 ;;
    --state) usage_value run_horizon $# "$1"; state="$2"; shift 2 ;;
    --port) usage_value run_horizon $# "$1"; port="$2"; shift 2 ;;
    --timeout-s) usage_value run_horizon $# "$1"; timeout_s="$2"; shift 2 ;;
    --loss) usage_value run_horizon $# "$1"; loss="$2"; shift 2 ;;
    --loss-seed) usage_value run_horizon $# "$1"; loss_seed="$2"; shift 2 ;;
    --round-timeout-ms) usage_value run_horizon $# "$1"; round_ms="$2"; shift 2 ;;
    --kill-station) usage_value run_horizon $# "$1"; kill_station="$2"; shift 2 ;;
    --kill-after-s) usage_value run_horizon $# "$1"; kill_after="$2"; shift 2 ;;
    --kill-when) usage_value run_horizon $# "$1"; kill_when="$2"; shift 2 ;;
    --pause-station) usage_value run_horizon $# "$1"; pause_station="$2"; shift 2 ;;
    --pause-after-s) usage_value run_horizon $# "$1"; pause_after="$2"; shift 2 ;;
    --pause-for-s) usage_value run_horizon $# "$1"; pause_for="$2"; shift 2 ;;
    --starve-in-turns) usage_value run_horizon $# "$1"; starve_for="$2"; shift 2 ;;
    --set) usage_value run_horizon $# "$1"; sets+=(--set "$2"); shift 2 ;;
    --no-plots) plots=0; shift ;;
    --ttl) usage_value run_horizon $# "$1"; ttl="$2"; shift 2 ;;
    --netns-grid) usage_value run_horizon $# "$1"; netns_grid="$2"; shift 2 ;;
    --netns-stations) usage_value run_horizon $# "$1"; IFS=, read -r -a netns_stations <<< "$2"; shift 2 ;;
    --log) usage_value run_horizon $# "$1"; log_mode="$2"; shift 2 ;;
    --test-lie) usage_value run_horizon $# "$1"; lie_station="${2%%:*}"; lie_factor="${2#*:}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage_unknown run_horizon "$1" ;;
  esac
done
case "$log_mode" in lean) lean=(--lean 20 --lean-tail 3) ;; full) lean=() ;;
  *) echo "run_horizon: --log: expected lean or full, got '$log_mode'" >&2; exit 2 ;; esac
[ -x "$bin/pev-grid" ] || { echo "run_horizon: $bin/pev-grid not built" >&2; exit 2; }
state="${state:-$out/state}"
[ -f "$config" ] || { echo "run_horizon: --config: expected a fleet config file, got '$config'" >&2; exit 2; }
describe=$(relay_errors run_horizon "$bin/pev-grid" --config "$config" --horizon "${horizon:--1}" --state "$state" "${sets[@]}" --describe) || exit 2
mkdir -p "$out"  # only once the arguments are known good: a refusal writes nothing
stations=$(printf '%s' "$describe" | python3 -c 'import json,sys; print(json.load(sys.stdin)["stations"])')
# The fleet's key files (docs/security.md "Keys"): fresh ones for a state directory that has none.
mkdir -p "$state"
[ -e "$state/keys/grid.key" ] || "$bin/pev-keygen" --stations "$stations" "$state/keys" 2>/dev/null ||
  { echo "run_horizon: cannot create the key files in $state/keys" >&2; exit 2; }
for flag in kill pause; do
  who="${flag}_station"; who="${!who}"
  if [ -n "$who" ] && ! { [ "$who" = grid ] || { [[ "$who" =~ ^[0-9]+$ ]] && [ "$who" -lt "$stations" ]; }; }; then
    echo "run_horizon: --$flag-station: expected grid or a station 0..$((stations - 1)), got '$who'" >&2; exit 2
  fi
done
[ -n "$horizon" ] || horizon=$(printf '%s' "$describe" | python3 -c 'import json,sys; print(json.load(sys.stdin)["horizon"])')
url="udpm://239.255.76.67:${port}?ttl=${ttl}&recv_buf_size=4194304"
# Where each process runs: here, or in a network namespace of its own host.
on_grid=(); [ -n "$netns_grid" ] && on_grid=(ip netns exec "$netns_grid")
on_station() { if [ ${#netns_stations[@]} -gt 0 ]; then on=(ip netns exec "${netns_stations[$(($1 % ${#netns_stations[@]}))]}"); else on=(); fi; }
common=(--config "$config" --horizon "$horizon" --state "$state" --out "$out" --lcm-url "$url" "${sets[@]}")
extra=()
[ -n "$loss" ] && extra+=(--loss "$loss")
[ -n "$loss_seed" ] && extra+=(--loss-seed "$loss_seed")
[ -n "$round_ms" ] && extra+=(--round-timeout-ms "$round_ms")

start_ns=$(date +%s%N)
log="$out/horizon_${horizon}.lcmlog"
# -f: this launcher owns OUT, and a rerun of a horizon replaces its log.
"${on_grid[@]}" "$bin/pev-logger" -f -l "$url" --fleet-agents $((stations + 1)) "${lean[@]}" "$log" > "$out/record.txt" 2> "$out/record.err" &
rec=$!
for _ in $(seq 100); do grep -q recording "$out/record.err" 2>/dev/null && break; sleep 0.05; done

declare -A pids
"${on_grid[@]}" "$bin/pev-benchmark" "${common[@]}" > "$out/benchmark.log" 2>&1 & pids[benchmark]=$!
# The benchmark must be subscribed before the stations publish their problems.
for _ in $(seq 600); do grep -q "ready" "$out/benchmark.log" 2>/dev/null && break; sleep 0.05; done
"${on_grid[@]}" "$bin/pev-grid" "${common[@]}" "${extra[@]}" > "$out/grid.log" 2>&1 & pids[grid]=$!
for i in $(seq 0 $((stations - 1))); do
  on_station "$i"
  lie=(); [ "$i" = "${lie_station:-}" ] && lie=(--test-lie "$lie_factor")  # an insider lying on its edges (tests)
  "${on[@]}" "$bin/pev-station" "${common[@]}" "${extra[@]}" "${lie[@]}" --station "$i" > "$out/station_$i.log" 2>&1 &
  pids[station_$i]=$!
done
# Who runs as which pid, "NAME PID" a line (NAME: grid, benchmark, station_I), for a driver that
# signals them (tools/chaos_day.py); written once every process has started, by rename.
for name in "${!pids[@]}"; do printf '%s %s\n' "$name" "${pids[$name]}"; done > "$out/pids.tmp" && mv "$out/pids.tmp" "$out/pids"
if [ -n "$kill_station" ]; then
  victim=${pids[station_$kill_station]:-${pids[grid]}}
  if [ -n "$kill_when" ]; then  # as soon as a file matches the glob (e.g. the victim's temp state file)
    ( until compgen -G "$kill_when" > /dev/null; do sleep 0.001; done; kill -KILL "$victim" 2>/dev/null ) &
  else
    ( sleep "${kill_after:-1}"; kill -KILL "$victim" 2>/dev/null ) &
  fi
  killer=$!
fi
if [ -n "$pause_station" ]; then  # SIGSTOP, then SIGCONT: a process frozen, not dead
  paused=${pids[station_$pause_station]:-${pids[grid]}}
  ( sleep "${pause_after:-1}"; kill -STOP "$paused" 2>/dev/null; sleep "${pause_for:-10}"; kill -CONT "$paused" 2>/dev/null ) &
  pauser=$!
fi
if [ -n "$starve_for" ]; then  # every process frozen in turn, one at a time
  ( sleep "${pause_after:-1}"
    for who in grid $(seq -f 'station_%g' 0 $((stations - 1))) grid; do
      kill -STOP "${pids[$who]}" 2>/dev/null || continue
      sleep "$starve_for"; kill -CONT "${pids[$who]}" 2>/dev/null && echo "$who" >> "$out/starved"
    done ) &
  starver=$!
fi

declare -A codes
deadline=$(( $(date +%s) + timeout_s ))
for name in "${!pids[@]}"; do
  pid=${pids[$name]}
  while kill -0 "$pid" 2>/dev/null && [ "$(date +%s)" -lt "$deadline" ]; do sleep 0.1; done
  if kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null; codes[$name]=124; wait "$pid" 2>/dev/null
  else wait "$pid"; codes[$name]=$?; fi
done
kill -INT "$rec" 2>/dev/null; wait "$rec" 2>/dev/null
# A killer or pauser still asleep must not signal a pid that may be reused once we are gone.
for helper in ${killer:-} ${pauser:-} ${starver:-}; do kill "$helper" 2>/dev/null; done
wall_s=$(python3 -c "print(($(date +%s%N) - $start_ns) / 1e9)")

codes_json=$(for n in "${!codes[@]}"; do printf '"%s": %s,' "$n" "${codes[$n]}"; done)
python3 - "$out" "$stations" "$wall_s" "{${codes_json%,}}" "$log" <<'PY'
import json, os, sys
out, stations, wall_s, codes, log = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), json.loads(sys.argv[4]), sys.argv[5]
def load(name):
    try:
        with open(os.path.join(out, name + ".json")) as f: return json.load(f)
    except (OSError, ValueError): return None
grid = load("grid") or {}
received, repeated, repeats, timed_out, dropped = 0, 0, 0, 0, {}
for name in ["grid", "benchmark"] + [f"station_{i}" for i in range(stations)]:
    s = load(name)
    if not s: continue
    received += s.get("messages_received", 0)
    repeats += s.get("repeats", 0)
    timed_out += s.get("timed_out_rounds", 0)
    for reason, n in s.get("messages_dropped", {}).items():
        # Not faults (DropReason's IsFault): our own heard back, copies of what was already held,
        # and a genuine message before the run was known.
        if reason == "repeat": repeated += n
        elif reason not in ("own_message", "unknown_run"): dropped[reason] = dropped.get(reason, 0) + n
summary = {
    "stations": stations, "exit_codes": codes, "warm_started": grid.get("warm_started"),
    "iterations": grid.get("iterations"), "termination": grid.get("termination"),
    "committed": grid.get("committed"), "reason": grid.get("reason"),
    "balance_error_max": grid.get("balance_error_max"), "f_final": grid.get("f_final"),
    "f_star": grid.get("f_star"), "relative_gap": grid.get("relative_gap"),
    "x_gap_inf_kw": grid.get("x_gap_inf_kw"), "epsilon_bound": grid.get("epsilon_bound"),
    "negotiated_x_gap_inf_kw": grid.get("negotiated_x_gap_inf_kw"),
    "negotiated_relative_gap": grid.get("negotiated_relative_gap"),
    "projection_kw": grid.get("projection_kw"), "projection_total_kw": grid.get("projection_total_kw"),
    "missing_stations": grid.get("missing_stations"), "negotiate_s": grid.get("negotiate_s"),
    "ipopt_solve_s": grid.get("ipopt_solve_s"), "wall_s": wall_s,
    "iterations_per_s": grid.get("iterations_per_s"),
    "seconds_to_relative_gap": grid.get("seconds_to_relative_gap"),
    "iterations_to_relative_gap": grid.get("iterations_to_relative_gap"),
    "messages_received": received, "repeats_sent": repeats, "messages_repeated": repeated, "messages_dropped": dropped,
    "timed_out_rounds": timed_out,
    "log": log, "plan": os.path.join(out, "plan.json"),
}
tmp = os.path.join(out, "summary.json.tmp")
with open(tmp, "w") as f:
    json.dump(summary, f, indent=1); f.flush(); os.fsync(f.fileno())
os.replace(tmp, os.path.join(out, "summary.json"))
print(f"horizon: exit codes grid={codes.get('grid')} benchmark={codes.get('benchmark')}, "
      f"{grid.get('iterations')} iterations, relative gap {grid.get('relative_gap')}, "
      f"balance {grid.get('balance_error_max')}, {wall_s:.1f} s -> {out}/summary.json")
PY
# A picture of the plan (Debian's matplotlib lives in the system interpreter).
[ "$plots" = 0 ] || /usr/bin/python3 "$here/tools/plots/plot_horizon.py" "$out" 2>/dev/null || echo "run_horizon: plot skipped (python3-matplotlib missing?)" >&2
# The launcher's exit code is the grid's (124 when it had to be killed at the timeout).
exit "${codes[grid]:-1}"
