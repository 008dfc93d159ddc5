#!/usr/bin/env python3
"""Two chargers that ignore their profiles from their first one keep the feeder under P(t)
(docs/ocpp.md "Faults keep the feeder safe"): trust after verification.

tools/run_day.sh --chargers ocpp --ignore-chargers 1,3 runs the real fleet over LCM with one
pev-charger per station and 40 simulated charge points (tools/ocpp/day_charge_points.py), two of
which accept every profile and draw their EV's full power. Run twice on the same window:
- with chargers.reserve_unverified=true: what the meters saw (pev-day's `metered`,
  from the endpoints' register readings) is never over P(t); both ignoring chargers are marked
  uncontrolled and never verified; every other charger that had an EV under a zero plan is
  verified, none is marked uncontrolled; no charge point saw a schema failure, a CALLERROR of
  ours or a wait that ran out;
- without it (the default: every charger trusted from its first transaction): the meters show the ignoring
  chargers over P(t), so the first run's 0 is the reserve's doing, not the window's.
Usage: ocpp_ignore_day_test.py REPO_ROOT BIN_DIR [K0 K1] (exit 0 on success)."""
import json
import os
import pathlib
import shutil
import sys
import tempfile

from ocpp_day_run import check, failures, ocpp_day, run

root, bin_dir = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
k0, k1 = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (78, 84)
ignoring = [1, 3]
work = pathlib.Path(tempfile.mkdtemp(prefix="pevsched_ocpp_ignore_"))
env = dict(os.environ, PEV_BIN_DIR=str(bin_dir))


def day(name, sets):
    out = work / name
    code = run(ocpp_day(root, k0, k1, out, ["--ignore-chargers", ",".join(map(str, ignoring))] + sets), env,
               f"ocpp_ignore {name}")
    check(code == 0, f"{name}: run_day.sh exited {code}")
    return out if code == 0 else None


def metered_over(out):
    summary = json.loads((out / "summary.json").read_text())
    print(f"[ocpp_ignore] {out.name}: fully served {summary['sessions_fully_served_share']:.3f} of "
          f"{summary['sessions_departed']} departed, delivered {summary['energy_delivered_kwh']:.2f} kWh")
    metered = summary.get("metered", {})
    check(len(metered.get("fleet_kw", [])) == k1 - k0 + 1, f"{out.name}: pev-day reported no metered power per slot")
    return metered.get("capacity_violation_kw_slots", float("inf"))


guarded = day("reserve_unverified", ["--set", "chargers.reserve_unverified=true"])
if guarded:
    over = metered_over(guarded)
    check(over <= 1e-6, f"with the reserve: {over} kW·slot over P(t) by the meters")
    log = json.loads((guarded / "ocpp" / "charge_points.json").read_text())
    verified = 0
    for i, cp in enumerate(log["charge_points"]):
        bad = [e for e in cp["events"] if e["dir"] in ("failure", "error_out", "timeout")]
        check(not bad, f"{cp['id']}: {bad[:3]}")
        state = json.loads((guarded / "state" / f"charger_{i}.json").read_text())
        marked = any(t["uncontrolled"] for t in state["transactions"].values())
        if i in ignoring:
            check(cp["sessions"], f"{cp['id']}: the ignoring charger had no EV in the window")
            check(marked and not state["verified"], f"{cp['id']} ignores its profiles: marked {marked}, verified {state['verified']}")
        else:
            check(not marked, f"{cp['id']} obeys and was marked uncontrolled")
            verified += state["verified"]
    check(verified > 0, "no obeying charger was verified")
    print(f"[ocpp_ignore] with the reserve: {over} kW·slot over P(t); {verified} chargers verified")

trusting = day("trust_on_first_use", [])
if trusting:
    over = metered_over(trusting)
    check(over > 0.1, f"without the reserve the ignoring chargers stayed under P(t) ({over} kW·slot): the window tests nothing")
    print(f"[ocpp_ignore] without it: {over} kW·slot over P(t)")

for f in failures:
    print(f)
if not failures:
    shutil.rmtree(work, ignore_errors=True)
sys.exit(1 if failures else 0)
