#!/usr/bin/env bash
# Runs a day of receding-horizon charging: for k = FROM..TO, the whole fleet is started from
# this shell for horizon k (tools/run_horizon.sh), negotiates [k, k+T), commits slot k and
# every pev-station applies it to its EV. Then pev-day writes the day's KPIs, the offline
# optimum and the baselines into OUT (README "A day of charging").
#
#   tools/run_day.sh [--config FILE] [--from K0] [--to K1] [--out DIR] [--port P]
#                    [--timeout-s S] [--round-timeout-ms MS] [--keep-logs all|first|none]
#                    [--no-baselines] [--no-plots] [--set key=value]...
#
# State lives in OUT/state (the stations' files and day.json, each written by temp file,
# fsync, rename). Killed at any point and started again with the same arguments, the day
# resumes at the first horizon day.json has not recorded as finished, and ends exactly as an
# uninterrupted run would (rerunning a horizon replaces its slot, never adds to it).
# Exit: 0 the day ran (horizons that committed nothing used the plan in force: see
# summary.json), 2 bad arguments or a state directory of another day, 1 pev-day failed.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${PEV_BIN_DIR:-$here/build/bin}"
config="$here/config/fleet.yaml"; k0=""; k1=""; out="out/day"; port=7667; timeout_s=600
round_ms=""; keep_logs="first"; report_flags=(); sets=(); set_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config="$2"; shift 2 ;;
    --from) k0="$2"; shift 2 ;;
    --to) k1="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --timeout-s) timeout_s="$2"; shift 2 ;;
    --round-timeout-ms) round_ms="$2"; shift 2 ;;
    --keep-logs) keep_logs="$2"; shift 2 ;;
    --no-baselines|--no-plots) report_flags+=("$1"); shift ;;
    --set) sets+=("$2"); set_args+=(--set "$2"); shift 2 ;;
    *) echo "run_day: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
case "$keep_logs" in all|first|none) ;; *) echo "run_day: --keep-logs must be all, first or none" >&2; exit 2 ;; esac
[ -x "$bin/pev-day" ] || { echo "run_day: $bin/pev-day not built" >&2; exit 2; }
describe=$("$bin/pev-grid" --config "$config" --horizon "${k0:--1}" --state /nonexistent "${set_args[@]}" --describe) || exit 2
[ -n "$k0" ] || k0=$(printf '%s' "$describe" | python3 -c 'import json,sys; print(json.load(sys.stdin)["horizon"])')
[ -n "$k1" ] || k1=$((k0 + 95))
[[ "$k0" =~ ^[0-9]+$ && "$k1" =~ ^[0-9]+$ && "$k1" -ge "$k0" ]] || { echo "run_day: --from/--to: expected 0 <= FROM <= TO, got '$k0' '$k1'" >&2; exit 2; }
state="$out/state"; mkdir -p "$state" "$out/horizons"
progress="$state/day.json"

# day.json: which day this state belongs to, and each finished horizon's outcome.
python3 - "$progress" "$config" "$k0" "$k1" "${sets[@]}" <<'PY' || exit 2
import json, os, sys
path, config, k0, k1, sets = sys.argv[1], os.path.abspath(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5:]
day = {"config": config, "sets": sets, "from_slot": k0, "to_slot": k1}
if os.path.exists(path):
    with open(path) as f: old = json.load(f)
    if any(old.get(key) != value for key, value in day.items()):
        sys.exit(f"run_day: {path} belongs to another day ({ {k: old.get(k) for k in day} }); use another --out")
    sys.exit(0)
day.update(next_slot=k0, horizons={})
with open(path + ".tmp", "w") as f: json.dump(day, f, indent=1); f.flush(); os.fsync(f.fileno())
os.replace(path + ".tmp", path)
PY
next=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["next_slot"])' "$progress")

extra=(); [ -n "$round_ms" ] && extra+=(--round-timeout-ms "$round_ms")
tty=0; [ -t 2 ] && tty=1
for ((k = next; k <= k1; k++)); do
  hdir="$out/horizons/$k"; rm -rf "$hdir"
  "$here/tools/run_horizon.sh" --config "$config" --horizon "$k" --out "$hdir" --state "$state" --port "$port" \
    --timeout-s "$timeout_s" --no-plots "${extra[@]}" "${set_args[@]}" > "$hdir.txt" 2>&1
  code=$?
  mv "$hdir.txt" "$hdir/run_horizon.txt" 2>/dev/null
  if [ "$keep_logs" = none ] || { [ "$keep_logs" = first ] && [ "$k" -ne "$k0" ]; }; then rm -f "$hdir"/*.lcmlog; fi
  python3 - "$progress" "$k" "$code" "$hdir/summary.json" <<'PY' || exit 1
import json, os, sys
path, k, code, summary = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
with open(path) as f: day = json.load(f)
try:
    with open(summary) as f: s = json.load(f)
except (OSError, ValueError):
    s = {}
day["horizons"][str(k)] = {"run_horizon_exit": code, "committed": bool(s.get("committed")),
    "reason": s.get("reason"), "iterations": s.get("iterations"), "relative_gap": s.get("relative_gap"),
    "balance_error_max": s.get("balance_error_max"), "wall_s": s.get("wall_s", 0.0),
    "exit_codes": s.get("exit_codes", {})}
day["next_slot"] = k + 1
with open(path + ".tmp", "w") as f: json.dump(day, f, indent=1); f.flush(); os.fsync(f.fileno())
os.replace(path + ".tmp", path)
PY
  if [ "$tty" = 1 ]; then
    printf '\rrun_day: horizon %d (%d of %d), run_horizon exit %d   ' "$k" $((k - k0 + 1)) $((k1 - k0 + 1)) "$code" >&2
  fi
done
[ "$tty" = 1 ] && printf '\n' >&2
"$bin/pev-day" --config "$config" --from "$k0" --to "$k1" --state "$state" --out "$out" "${report_flags[@]}" "${set_args[@]}"
