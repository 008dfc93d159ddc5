#!/usr/bin/env bash
# A real-fleet day under a cut announced mid-day through a real OpenADR 3 VTN, and the same day
# with the cut known in advance from a file: docs/openadr.md "A signalled day of the real fleet".
# It runs test/openadr/vtn_fleet_day.py, the ctest case OpenAdrVtn.fleet_day, over slots
# FROM..TO, the operator creating the cut (DEFAULT -> CUT kW for two hours from slot AT) just
# before horizon AT. Prints fully served, energy, cost and kW.slot over the signalled cap of both
# days; fails as the test would (a horizon not committed, any kW.slot over the signalled cap, a
# cut that does not bind: with --at 72 no horizon before it had planned over 10 kW in 72..79).
# More than 8 stations run on the one udpm port 31130 (lcm.agent_groups false). Needs
# tools/setup.sh --vtn and a build (PEV_BIN_DIR, default build/bin).
#   tools/bench/openadr_fleet_day.sh [--from K0] [--to K1] [--at K] [--stations N]
#                                    [--default-kw P] [--cut-kw P] [--budget test|default]
#   defaults: --from 64 --to 95 --at 80 --stations 8 --default-kw 60 --cut-kw 10 --budget test
#   --budget test: the ctest case's 16-slot horizons, 300 iterations, dt 0.01; default: the
#   shipped config/fleet.yaml (96 slots, its warm and arrival budgets).
# A whole day of the default fleet: --from 0 --to 95 --stations 40 --default-kw 150 --cut-kw 40
#   --at 76 --budget default (run it under nice -n 10).
set -uo pipefail
source "$(dirname "$0")/../lib/usage.sh"
here="$(cd "$(dirname "$0")/../.." && pwd)"
from=64; to=95; cut=80; stations=8; default_kw=60; cut_kw=10; budget=test
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --from) usage_value openadr_fleet_day $# "$1"; from="$2"; shift 2 ;;
    --to) usage_value openadr_fleet_day $# "$1"; to="$2"; shift 2 ;;
    --at) usage_value openadr_fleet_day $# "$1"; cut="$2"; shift 2 ;;
    --stations) usage_value openadr_fleet_day $# "$1"; stations="$2"; shift 2 ;;
    --default-kw) usage_value openadr_fleet_day $# "$1"; default_kw="$2"; shift 2 ;;
    --cut-kw) usage_value openadr_fleet_day $# "$1"; cut_kw="$2"; shift 2 ;;
    --budget) usage_value openadr_fleet_day $# "$1"; budget="$2"; shift 2 ;;
    *) usage_unknown openadr_fleet_day "$1" ;;
  esac
done
for v in "$from" "$to" "$cut"; do
  [[ "$v" =~ ^[0-9]+$ ]] || { echo "openadr_fleet_day: '$v' is not a slot number" >&2; exit 2; }
done
[[ "$stations" =~ ^[1-9][0-9]*$ ]] || { echo "openadr_fleet_day: --stations: '$stations' is not a count" >&2; exit 2; }
for v in "$default_kw" "$cut_kw"; do
  [[ "$v" =~ ^[0-9]+(\.[0-9]+)?$ ]] || { echo "openadr_fleet_day: '$v' is not a power in kW" >&2; exit 2; }
done
[ "$budget" = test ] || [ "$budget" = default ] ||
  { echo "openadr_fleet_day: --budget: expected test or default, got '$budget'" >&2; exit 2; }
[ "$from" -lt "$cut" ] && [ "$cut" -le "$to" ] ||
  { echo "openadr_fleet_day: the cut $cut must fall after FROM $from and by TO $to" >&2; exit 2; }
PEV_FLEET_DAY="$from:$to:$cut" PEV_FLEET_STATIONS="$stations" PEV_FLEET_CAPS="$default_kw:$cut_kw" \
  PEV_FLEET_BUDGET="$budget" exec python3 "$here/test/openadr/vtn_test.py" fleet_day "$here" "${PEV_BIN_DIR:-$here/build/bin}"
