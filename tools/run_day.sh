#!/usr/bin/env bash
# Runs a day of receding-horizon charging: for k = FROM..TO, the whole fleet is started from
# this shell for horizon k (tools/run_horizon.sh), negotiates [k, k+T), commits slot k and
# every pev-station applies it to its EV. Then pev-day writes the day's KPIs, the offline
# optimum and the baselines into OUT (docs/day.md "A day of charging").
#
#   tools/run_day.sh [--config FILE] [--from K0] [--to K1] [--out DIR] [--port P]
#                    [--timeout-s S] [--round-timeout-ms MS] [--keep-logs all|first|none]
#                    [--no-baselines] [--no-plots] [--log lean|full] [--set key=value]...
#                    [--horizon-hook EXE] [--chargers file|ocpp] [--charger-port P]
#                    [--ignore-chargers I,J] [--charger-mix mixed|watts]
#
# --chargers ocpp: the stations' sessions come from their chargers over OCPP, not the scenario
# file (--set chargers.source=ocpp): one pev-charger per station (station i on
# 127.0.0.(2 + i):P, --charger-port, 9200 by default) and one process of simulated charge points
# (tools/ocpp/day_charge_points.py, which plug in the scenario's EVs) run in lockstep with the
# horizons on a compressed scenario clock (tools/lib/ocpp_day.sh;
# docs/ocpp.md "A day over OCPP"); --ignore-chargers lists stations whose chargers ignore their
# profiles; --charger-mix watts makes every charger take watts (no amps-only ones); every fleet
# process gets --set station.charger_unit with the chargers' units (OUT/ocpp/fleet_set). Such a day
# cannot resume (the simulated EVs live in one process): give it a fresh --out.
#
# --horizon-hook EXE: before each horizon k, runs `EXE k OUT`; each line it prints is one more
# argument to run_horizon.sh for that horizon (read as data, never evaluated as shell), e.g.
# `--loss` and `0.1`. A hook that fails stops the day (exit 1). tools/chaos_day.py uses it.
#
# --log: each horizon's LCM log, lean (default) or full (tools/run_horizon.sh --log).
# Progress: one line per finished horizon (k, committed, iterations, gap, wall time), on stdout
# when it is not a terminal; on a terminal, one line on stderr rewritten in place.
# State lives in OUT/state (the stations' files and day.json, each written by temp file,
# fsync, rename). Killed at any point and started again with the same arguments, the day
# resumes at the first horizon day.json has not recorded as finished, and ends exactly as an
# uninterrupted run would (rerunning a horizon replaces its slot, never adds to it).
# Exit: 0 the day ran (horizons that committed nothing used the plan in force: see
# summary.json), 2 bad arguments, a state directory of another day or a bad day.json (nothing
# runs), 1 pev-day failed, 3 no horizon of the day committed (pev-day's code; report written).
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
source "$here/tools/lib/usage.sh"
source "$here/tools/lib/relay.sh"
bin="${PEV_BIN_DIR:-$here/build/bin}"
config="$here/config/fleet.yaml"; k0=""; k1=""; out="out/day"; port=7667; timeout_s=600
round_ms=""; keep_logs="first"; report_flags=(); set_args=(); hook=""; log_mode=lean
chargers=file; charger_port=9200; ignore_chargers=""; charger_mix=mixed
while [ $# -gt 0 ]; do
  case "$1" in
    --config) usage_value run_day $# "$1"; config="$2"; shift 2 ;;
    --from) usage_value run_day $# "$1"; k0="$2"; shift 2 ;;
    --to) usage_value run_day $# "$1"; k1="$2"; shift 2 ;;
    --out) usage_value run_day $# "$1"; out="$2"; shift 2 ;;
    --port) usage_value run_day $# "$1"; port="$2"; shift 2 ;;
    --timeout-s) usage_value run_day $# "$1"; timeout_s="$2"; shift 2 ;;
    --round-timeout-ms) usage_value run_day $# "$1"; round_ms="$2"; shift 2 ;;
    --keep-logs) usage_value run_day $# "$1"; keep_logs="$2"; shift 2 ;;
    --log) usage_value run_day $# "$1"; log_mode="$2"; shift 2 ;;
    --no-baselines|--no-plots) report_flags+=("$1"); shift ;;
    --set) usage_value run_day $# "$1"; set_args+=(--set "$2"); shift 2 ;;
    --horizon-hook) usage_value run_day $# "$1"; hook="$2"; shift 2 ;;
    --chargers) usage_value run_day $# "$1"; chargers="$2"; shift 2 ;;
    --charger-port) usage_value run_day $# "$1"; charger_port="$2"; shift 2 ;;
    --ignore-chargers) usage_value run_day $# "$1"; ignore_chargers="$2"; shift 2 ;;
    --charger-mix) usage_value run_day $# "$1"; charger_mix="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage_unknown run_day "$1" ;;
  esac
done
case "$keep_logs" in all|first|none) ;; *) echo "run_day: --keep-logs must be all, first or none" >&2; exit 2 ;; esac
[ -z "$hook" ] || [ -x "$hook" ] || { echo "run_day: --horizon-hook: '$hook' is not an executable" >&2; exit 2; }
case "$chargers" in file|ocpp) ;; *) echo "run_day: --chargers: expected file or ocpp, got '$chargers'" >&2; exit 2 ;; esac
[[ "$charger_port" =~ ^[1-9][0-9]{0,4}$ ]] && [ "$charger_port" -le 65535 ] || { echo "run_day: --charger-port: expected a TCP port, got '$charger_port'" >&2; exit 2; }
[[ "$ignore_chargers" =~ ^([0-9]+(,[0-9]+)*)?$ ]] || { echo "run_day: --ignore-chargers: expected station numbers like 3,7, got '$ignore_chargers'" >&2; exit 2; }
case "$charger_mix" in mixed|watts) ;; *) echo "run_day: --charger-mix: expected mixed or watts, got '$charger_mix'" >&2; exit 2 ;; esac
if [ "$chargers" = ocpp ]; then
  # Every station's charger as the fleet's actuator (before the caller's --set, which wins).
  source "$here/tools/lib/ocpp_day.sh"
  set_args=(--set "$(ocpp_day_fleet_set)" "${set_args[@]}" --set chargers.source=ocpp)
fi
case "$log_mode" in lean|full) ;; *) echo "run_day: --log: expected lean or full, got '$log_mode'" >&2; exit 2 ;; esac
[ -x "$bin/pev-day" ] && [ -x "$bin/pev-day-progress" ] || { echo "run_day: $bin/pev-day or pev-day-progress not built" >&2; exit 2; }
# No value from a file or an argument is ever evaluated as shell: --from/--to are checked as
# plain digits before any arithmetic, and day.json is read and written only by pev-day-progress
# (src/day/day_progress.hpp), which prints the horizons still to run as validated integers.
digits='^(0|[1-9][0-9]{0,8})$'
[ -z "$k0" ] || [[ "$k0" =~ $digits ]] || { echo "run_day: --from: expected a slot, got '$k0'" >&2; exit 2; }
[ -z "$k1" ] || [[ "$k1" =~ $digits ]] || { echo "run_day: --to: expected a slot, got '$k1'" >&2; exit 2; }
[ -f "$config" ] || { echo "run_day: --config: expected a fleet config file, got '$config'" >&2; exit 2; }
describe=$(relay_errors run_day "$bin/pev-grid" --config "$config" --horizon "${k0:--1}" --state /nonexistent "${set_args[@]}" --describe) || exit 2
[ -n "$k0" ] || k0=$(printf '%s' "$describe" | python3 -c 'import json,sys; print(int(json.load(sys.stdin)["horizon"]))')
[[ "$k0" =~ $digits ]] || { echo "run_day: the config's fleet.horizon is not a slot: '$k0'" >&2; exit 2; }
[ -n "$k1" ] || k1=$((k0 + 95))
[ "$k1" -ge "$k0" ] || { echo "run_day: --from/--to: expected 0 <= FROM <= TO, got '$k0' '$k1'" >&2; exit 2; }
state="$out/state"; mkdir -p "$state" "$out/horizons"
progress="$state/day.json"

# day.json: which day this state belongs to, and each finished horizon's outcome. A file of
# another day, or one whose next_slot is not a slot of this day, exits 2 and runs nothing.
todo=$(relay_errors run_day "$bin/pev-day-progress" start --progress "$progress" --config "$config" --from "$k0" --to "$k1" "${set_args[@]}") || exit 2

# --keep-logs first: the log kept is of the first horizon in which an EV charges (its committed
# plan.json gives some station power above 1 W in slot 0, the slot it commits); until one does,
# the day's first horizon's log is kept in its place. OUT/horizons/kept_log says which: "K
# charging S" (S: the first station that charges) or "K first" (written by rename, so a
# resumed day goes on from it).
kept_file="$out/horizons/kept_log"
charges() {
  python3 - "$1/plan.json" <<'PY'
import json, sys
try:
    with open(sys.argv[1]) as f: plan = json.load(f)
except (OSError, ValueError):
    sys.exit(1)
charging = [i for i, row in enumerate(plan.get("x_kw", [])) if plan.get("committed") and row and row[0] > 1e-3]
print(charging[0] if charging else "")
sys.exit(0 if charging else 1)
PY
}
keep_first_charging() {
  local k=$1 kept="" why="" station
  [ -f "$kept_file" ] && read -r kept why < "$kept_file"
  [[ "$kept" =~ $digits ]] || kept=""
  if [ "${why% *}" = charging ] && [ "$kept" != "$k" ]; then rm -f "$out/horizons/$k"/*.lcmlog; return; fi
  if station=$(charges "$out/horizons/$k"); then why="charging $station"
  elif [ -z "$kept" ] || [ "$kept" = "$k" ]; then why=first
  else rm -f "$out/horizons/$k"/*.lcmlog; return; fi
  [ -z "$kept" ] || [ "$kept" = "$k" ] || rm -f "$out/horizons/$kept"/*.lcmlog
  printf '%s %s\n' "$k" "$why" > "$kept_file.tmp" && mv "$kept_file.tmp" "$kept_file"
}

if [ "$chargers" = ocpp ]; then
  first=""; for k in $todo; do first=$k; break; done
  [ "$first" = "$k0" ] || { echo "run_day: --chargers ocpp: a day over OCPP cannot resume; give it a fresh --out" >&2; exit 2; }
  [ -x "$bin/pev-charger" ] && [ -x "$bin/pev-declare" ] && [ -x "$here/.venv/bin/python" ] ||
    { echo "run_day: --chargers ocpp needs $bin/pev-charger, pev-declare and the venv (tools/setup.sh)" >&2; exit 2; }
  trap ocpp_day_stop EXIT
  ocpp_day_start || exit 2
fi

extra=(); [ -n "$round_ms" ] && extra+=(--round-timeout-ms "$round_ms")
tty=0; [ -t 1 ] && [ -t 2 ] && tty=1
for k in $todo; do
  hdir="$out/horizons/$k"; rm -rf "$hdir"
  hooked=()
  if [ -n "$hook" ]; then
    hook_out=$("$hook" "$k" "$out") || { echo "run_day: --horizon-hook failed before horizon $k" >&2; exit 1; }
    [ -z "$hook_out" ] || mapfile -t hooked <<< "$hook_out"
  fi
  if [ "$chargers" = ocpp ]; then ocpp_day_step "$k" || exit 1; fi
  "$here/tools/run_horizon.sh" --config "$config" --horizon "$k" --out "$hdir" --state "$state" --port "$port" \
    --timeout-s "$timeout_s" --no-plots --log "$log_mode" "${extra[@]}" "${set_args[@]}" "${hooked[@]}" > "$hdir.txt" 2>&1
  code=$?
  mv "$hdir.txt" "$hdir/run_horizon.txt" 2>/dev/null
  case "$keep_logs" in none) rm -f "$hdir"/*.lcmlog ;; first) keep_first_charging "$k" ;; esac
  "$bin/pev-day-progress" record --progress "$progress" --horizon "$k" --exit "$code" --summary "$hdir/summary.json" || exit 1
  # The horizon's figures, read from its summary.json (a JSON reader, never the shell).
  line=$(python3 - "$hdir/summary.json" "$k" "$code" <<'PY'
import json, sys
path, k, code = sys.argv[1], sys.argv[2], sys.argv[3]
try:
    with open(path) as f: s = json.load(f)
except (OSError, ValueError):
    s = {}
gap = s.get("relative_gap")
wall = s.get("wall_s")
print(f"horizon {k}: committed {'yes' if s.get('committed') else 'no'}, {s.get('iterations')} iterations, "
      f"gap {'-' if gap is None else format(gap, '.2e')}, "
      f"{'-' if wall is None else format(wall, '.1f')} s, run_horizon exit {code}")
PY
)
  if [ "$tty" = 1 ]; then
    printf '\rrun_day: %s (%s..%s)   ' "$line" "$k0" "$k1" >&2
  else
    printf 'run_day: %s\n' "$line"
  fi
done
[ "$tty" = 1 ] && printf '\n' >&2
if [ "$chargers" = ocpp ]; then ocpp_day_finish || { echo "run_day: the charge points failed (see $out/ocpp/logs)" >&2; exit 1; }; fi
"$bin/pev-day" --config "$config" --from "$k0" --to "$k1" --state "$state" --out "$out" "${report_flags[@]}" "${set_args[@]}"
