#!/usr/bin/env python3
"""A day over OCPP (docs/ocpp.md "A day over OCPP") equals `pev-sim --day` on the same scenario.

tools/run_day.sh --chargers ocpp runs the real fleet over LCM with one pev-charger per station
and 40 simulated charge points (tools/ocpp/day_charge_points.py: 1.6 and 2.0.1, amps-only
ones, ones with 24 periods at most) for the window [K0, K1]; pev-sim --day runs the same window
in process from the scenario file. Checked:
- every charge point's session, as its meter saw it (stored energy: eta times what it drew),
  against pev-sim's energy for the same session (station, arrival), within 0.1 % of what the
  session asked for (the issue's target). pev-sim runs with the day's own
  station.charger_unit (OUT/ocpp/fleet_set, the units its endpoints send): its actuator takes
  each limit rounded down as the chargers do (ocpp/charging_limit.hpp, the one rule);
- that this equality is not trivial: some EV drew less than its own limit (the plan, not the
  EV, decided), some charger's rounding cut a limit below the committed x (the resolution
  mattered), and pev-sim without the chargers' units (the exact actuator) is further off than
  with them;
- what each charger drew never above the plan its station committed for that slot
  (plan.json; its column sums are what pev-grid kept under P(t)), and pev-day's kW·slot over
  the cap 0 on both days;
- pev-day's energy KPIs of both days within 0.1 % of the energy requested, and the OCPP day's
  metered fleet power per slot (from the endpoints' register readings) what the charge points
  drew within the meters' whole Wh, 0 kW·slot over the cap;
- no charge point saw a schema failure, a CALLERROR of ours or a wait that ran out, and every
  EV got an accepted TxProfile in its charger's unit.
MIX watts (run_day.sh --charger-mix watts) leaves out the amps-only chargers.
Usage: ocpp_day_test.py REPO_ROOT BIN_DIR [K0 K1 [MIX]] (exit 0 on success)."""
import csv
import json
import math
import os
import pathlib
import shutil
import sys
import tempfile

from ocpp_day_run import BUDGET as sets, check, failures, ocpp_day, run as run_step

root, bin_dir = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
k0, k1 = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (64, 71)
mix = sys.argv[5] if len(sys.argv) > 5 else "mixed"
config = root / "config" / "fleet.yaml"
work = pathlib.Path(tempfile.mkdtemp(prefix="pevsched_ocpp_day_"))
env = dict(os.environ, PEV_BIN_DIR=str(bin_dir))


def run(cmd):
    return run_step(cmd, env, "ocpp_day")


ocpp, simd = work / "ocpp", work / "sim"
# Trust after verification holds each charger's first EV at 0 for a horizon while its full power
# is reserved; the model's charger obeys by construction and needs no test, so this equality is
# of the day that trusts every charger (ocpp_ignore_day_test.py tests the reserve).
trust = ["--set", "chargers.reserve_unverified=false"]
code = run(ocpp_day(root, k0, k1, ocpp, ["--charger-mix", mix] + trust))
check(code == 0, f"run_day.sh --chargers ocpp exited {code}")
# The day's chargers as pev-sim's actuator: the --set run_day.sh gave every fleet process.
fleet_set = ["--set", (ocpp / "ocpp" / "fleet_set").read_text().strip()] if code == 0 else []
exact = work / "sim_exact"
code = code or run([bin_dir / "pev-sim", "--config", config, "--day", f"{k0}:{k1}", "--out", simd] + sets + fleet_set)
code = code or run([bin_dir / "pev-day", "--state", simd / "state", "--out", simd / "score", "--no-plots",
                    "--no-baselines"])  # with day.json's --sets, fleet_set among them
code = code or run([bin_dir / "pev-sim", "--config", config, "--day", f"{k0}:{k1}", "--out", exact] + sets)
if code != 0:
    for f in (ocpp / "ocpp" / "logs").glob("*.log") if (ocpp / "ocpp" / "logs").exists() else []:
        text = f.read_text()
        if text.strip():
            print(f"--- {f.name}\n{text[-1500:]}")
    print("\n".join(failures) or "a step failed")
    sys.exit(1)

# pev-sim's energy per session: its station files name the scenario's sessions by row.
rows = [r for r in csv.DictReader(line for line in open(root / "config" / "data" / "default_sessions.csv")
                                  if not line.startswith("#"))]


def sim_energy(state):
    out = {}
    for path in (state / "state").glob("station_*.json"):
        for k, c in json.loads(path.read_text())["committed"].items():
            if c["session"] >= 0 and k0 <= int(k) <= k1:
                r = rows[c["session"]]
                key = (int(r["station"]), int(r["arrival_slot"]))
                out[key] = out.get(key, 0.0) + c["energy_kwh"]
    return out


sim_kwh, exact_kwh = sim_energy(simd), sim_energy(exact)

# A round that timed out (a loaded machine) lets the fleet's negotiation depart from pev-sim's
# kernel, which never waits: the 60 s round time-out above is there so that none does.
for k in range(k0, k1 + 1):
    try:
        timed_out = json.loads((ocpp / "horizons" / str(k) / "grid.json").read_text()).get("timed_out_rounds", 0)
    except (OSError, ValueError):
        timed_out = None
    check(timed_out == 0, f"horizon {k}: {timed_out} negotiation rounds timed out (the day cannot equal pev-sim's)")

# The OCPP day's committed plans: slot k's column of horizon k's plan; a horizon that committed
# nothing leaves the plan in force (the last committed one, its column for k).
planned, in_force = {}, None
for k in range(k0, k1 + 1):
    try:
        plan = json.loads((ocpp / "horizons" / str(k) / "plan.json").read_text())
    except (OSError, ValueError):
        plan = {}
    if plan.get("committed"):
        in_force = (k, plan["x_kw"])
    if in_force:
        for i, row in enumerate(in_force[1]):
            planned[(i, k)] = row[k - in_force[0]] if k - in_force[0] < len(row) else 0.0

def taken(x_kw, units):
    """What a charger takes of x, by OCPP's rule (docs/ocpp.md "Profiles"), computed here apart:
    W to 0.1 W, or A per phase on 3 x 230 V to 0.1 A, rounded down."""
    per = 1.0 if units != ["A"] else 0.69  # kW per unit, times 1000
    return math.floor(x_kw / per * 1e4 * (1 + 1e-12) + 1e-9) / 1e4 * per


log = json.loads((ocpp / "ocpp" / "charge_points.json").read_text())
worst_plain, worst_watts, worst_exact, compared, interior, rounded = 0.0, 0.0, 0.0, 0, 0, 0
for i, cp in enumerate(log["charge_points"]):
    bad = [e for e in cp["events"] if e["dir"] in ("failure", "error_out", "timeout")]
    check(not bad, f"{cp['id']}: {bad[:3]}")
    tx = [e for e in cp["events"] if e["dir"] == "profile" and e["purpose"] == "TxProfile"]
    check(all(e["status"] == "Accepted" for e in tx), f"{cp['id']}: a TxProfile was not accepted")
    check(all(e["unit"] in cp["units"] for e in tx), f"{cp['id']}: a TxProfile in a unit it does not take")
    check(tx or not cp["sessions"], f"{cp['id']}: an EV plugged in and no TxProfile")
    for s in cp["sessions"]:
        key = (i, s["arrival"])
        want = sim_kwh.get(key, 0.0)
        err = abs(s["stored_kwh"] - want)
        compared += 1
        worst_plain = max(worst_plain, err / s["energy_kwh"])
        worst_exact = max(worst_exact, abs(s["stored_kwh"] - exact_kwh.get(key, 0.0)) / s["energy_kwh"])
        if cp["units"] != ["A"]:
            worst_watts = max(worst_watts, err / s["energy_kwh"])
        check(err <= 1e-3 * s["energy_kwh"] + 1e-9,
              f"station {i} session from slot {s['arrival']}: metered {s['stored_kwh']:.6f} kWh, pev-sim {want:.6f}")
        for k, p in s["drawn_kw"].items():
            plan = planned.get((i, int(k)), 0.0)
            check(p <= plan + 1e-9, f"station {i} slot {k}: drew {p} kW, its plan {plan}")
            interior += 1e-3 < p < min(s["max_power_kw"], 11.0) - 1e-3
            rounded += abs(p - taken(plan, cp["units"])) < 1e-12 and p < plan - 1e-12
check(compared > 0, "no session in the window")
# Every endpoint told its charger the meter's sample interval (the slot, as the day meters), and
# each charge point accepted it (ChangeConfiguration in 1.6, SetVariables in 2.0.1).
for i, cp in enumerate(log["charge_points"]):
    counters = json.loads((ocpp / "state" / f"charger_{i}.counters.json").read_text())
    check(counters.get("meter_interval_set", 0) >= 1, f"{cp['id']}: the meter interval was not set: {counters}")
    check(any(e["dir"] == "configuration" and e["value"] == "900" for e in cp["events"]),
          f"{cp['id']}: the charge point never saw the meter interval")
# Equality is not trivial: the negotiation, not the EVs' limits, set some draws; the chargers'
# rounding cut some (by at most one 0.1 A step, 69 W); and the exact actuator is further off.
check(interior > 0, "every EV drew 0 or its own limit: the plans decided nothing")
check(rounded > 0, "no charger's rounding cut a limit: the resolution was never tested")
check(worst_exact > worst_plain, f"pev-sim without the chargers' units is as close ({worst_exact:.2e}) as with them")
check(sum(1 for v in sim_kwh.values() if v > 0) <= compared, "pev-sim charged a session no charge point had")

a = json.loads((ocpp / "summary.json").read_text())
b = json.loads((simd / "score" / "summary.json").read_text())
scale = max(b.get("energy_requested_kwh", 0.0), 1.0)
for key in ("energy_requested_kwh", "energy_delivered_kwh", "unmet_energy_kwh", "energy_delivered_open_kwh",
            "energy_drawn_kwh"):
    check(abs(a[key] - b[key]) <= 1e-3 * scale, f"pev-day {key}: OCPP {a[key]}, pev-sim {b[key]}")
for key in ("sessions_departed", "sessions_open_at_end"):
    check(a[key] == b[key], f"pev-day {key}: OCPP {a[key]}, pev-sim {b[key]}")
for s in (a, b):
    check(s["capacity_violation_kw_slots"] == 0, f"kW·slot over the cap: {s['capacity_violation_kw_slots']}")
# What the meters saw (pev-day's "metered", from the endpoints' register readings) is what the
# charge points drew, within each meter's whole Wh (2 Wh a transaction and slot, 8 W), and under P(t).
metered = a.get("metered", {})
check(metered.get("capacity_violation_kw_slots", 1.0) <= 1e-6, f"metered kW·slot over the cap: {metered}")
for k, kw in zip(range(k0, k1 + 1), metered.get("fleet_kw", [])):
    drew = [s["drawn_kw"][str(k)] for cp in log["charge_points"] for s in cp["sessions"] if str(k) in s["drawn_kw"]]
    check(abs(kw - sum(drew)) <= 0.008 * len(drew) + 1e-9, f"slot {k}: metered {kw} kW, the charge points drew {sum(drew)}")
check(len(metered.get("fleet_kw", [])) == k1 - k0 + 1, "pev-day reported no metered power per slot")
print(f"[ocpp_day] slots {k0}..{k1}: {compared} sessions, worst |metered - pev-sim| / asked = {worst_plain:.2e} "
      f"(on chargers that take watts {worst_watts:.2e}; pev-sim's exact actuator {worst_exact:.2e}); "
      f"{interior} draws below the EV's limit, {rounded} cut by a charger's rounding; "
      f"delivered {a['energy_delivered_kwh']:.4f} vs {b['energy_delivered_kwh']:.4f} kWh, "
      f"drawn {a['energy_drawn_kwh']:.4f} vs {b['energy_drawn_kwh']:.4f} kWh")
for f in failures:
    print(f)
if not failures:
    shutil.rmtree(work, ignore_errors=True)
sys.exit(1 if failures else 0)
