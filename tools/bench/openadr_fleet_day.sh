#!/usr/bin/env bash
# A longer real-fleet day under a cut announced mid-day through a real OpenADR 3 VTN, and the
# same day with the cut known in advance from a file:
# docs/openadr.md "A signalled day of the real fleet".
# It runs test/openadr/vtn_fleet_day.py, the ctest case OpenAdrVtn.fleet_day, over slots
# FROM..TO, the operator creating the cut (60 -> 10 kW for two hours from slot CUT) just before
# horizon CUT. Prints fully served, energy and cost of both days; fails as the test would (a
# horizon not committed, any kW.slot over the signalled cap, a cut that does not bind: with CUT
# 72 no horizon before it had planned over 10 kW in 72..79). Needs tools/setup.sh --vtn and a build.
#   tools/bench/openadr_fleet_day.sh [FROM] [TO] [CUT]     (default 64 95 80)
set -uo pipefail
source "$(dirname "$0")/../lib/usage.sh"
usage_positional openadr_fleet_day "$@"
[ $# -le 3 ] || usage_unknown openadr_fleet_day "${@: -1}"
here="$(cd "$(dirname "$0")/../.." && pwd)"
from="${1:-64}"; to="${2:-95}"; cut="${3:-80}"
for v in "$from" "$to" "$cut"; do
  [[ "$v" =~ ^[0-9]+$ ]] || { echo "openadr_fleet_day: '$v' is not a slot number" >&2; exit 2; }
done
[ "$from" -lt "$cut" ] && [ "$cut" -le "$to" ] ||
  { echo "openadr_fleet_day: the cut $cut must fall after FROM $from and by TO $to" >&2; exit 2; }
PEV_FLEET_DAY="$from:$to:$cut" exec python3 "$here/test/openadr/vtn_test.py" fleet_day "$here" "${PEV_BIN_DIR:-$here/build/bin}"
