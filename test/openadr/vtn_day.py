"""A short day under a cut signalled through the VTN, and the same day with the cut known in
advance from a hand-written signal file: pev-sim --day (the fleet's in-process twin, docs/day.md)
on 8 stations, slots 68..79 (17:00-20:00 local), the cap cut from 60 kW to 20 kW over 70..77
(two hours), then pev-day scoring both and pev-signals reporting the last committed slot."""
import csv
import decimal
import json
import pathlib
import subprocess
import time

from vtn_harness import Fail, cap_event, run_signals, signals_config

K0, K1, CUT, CUT_SLOTS = 68, 79, 20.0, range(70, 78)


def check(ok, what):
    if not ok:
        raise Fail(what)


def run(cmd):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=900)
    check(r.returncode == 0, f"{cmd[0]} exited {r.returncode}: {r.stderr[-3000:]}")
    return r


def day(root, bin_dir, work, name, sets):
    out = work / name
    run([bin_dir / "pev-sim", "--config", root / "config/fleet.yaml", "--day", f"{K0}:{K1}", "--out", out] + sets)
    run([bin_dir / "pev-day", "--state", out / "state", "--out", out / "score", "--no-baselines", "--no-plots"])
    rows = list(csv.DictReader(open(out / "score" / "day.csv")))
    return json.loads((out / "score" / "summary.json").read_text()), rows, out


def check_day(summary, rows, event_id):
    check(summary["horizons_committed"] == summary["horizons"] == K1 - K0 + 1, f"every horizon commits: {summary}")
    check(summary["capacity_violation_kw_slots"] == 0.0, f"0 kW.slot over the signalled cap: {summary}")
    for r in rows:
        k, p = int(r["slot"]), float(r["available_kw"])
        want = CUT if k in CUT_SLOTS else 60.0
        check(p == want, f"slot {k}: P(t) {p}, the signal says {want}")
        check(float(r["fleet_kw"]) <= p + 1e-9, f"slot {k}: the fleet drew {r['fleet_kw']} kW over {p}")
        check(r["signal_cap_source"] == ("event" if k in CUT_SLOTS else "default"), f"slot {k}: source {r}")
        check(r["signal_cap_event"] == (event_id if k in CUT_SLOTS else ""), f"slot {k}: event {r}")


def run_day_case(vtn, work, root, bin_dir):
    sessions = work / "s8.csv"
    run([bin_dir / "pev-scenario", "--config", root / "config/fleet.yaml", "--set", "fleet.stations=8",
         "--out", sessions])
    fleet = ["fleet.stations=8", "fleet.slots=16", f"fleet.sessions_file={sessions}",
             "termination.max_iterations=400", "dynamics.dt=0.01"]
    vtn.add_ven_user("pevsched", "pevsched-secret")
    pid = vtn.add_program("feeder")
    # Slot 70 is 17:30 local (CEST) = 15:30Z; two hours = slots 70..77.
    event_id = vtn.add_event(cap_event(pid, "evening cut", "2023-06-05T15:30:00Z", "PT2H", [CUT]))
    sig = work / "signal_vtn.json"
    r = run_signals(bin_dir, root, signals_config(vtn.url, "feeder", sig))
    check(r.returncode == 0 and json.loads(sig.read_text())["polls_ok"] == 1, f"pev-signals: {r.stderr}")
    sets = [a for s in fleet for a in ("--set", s)]
    vtn_summary, vtn_rows, vtn_out = day(root, bin_dir, work, "vtn", sets + signals_config(vtn.url, "feeder", sig))
    check_day(vtn_summary, vtn_rows, event_id)

    # The same cut known in advance from a file (written here, not by pev-signals).
    known = work / "signal_file.json"
    known.write_text(json.dumps({
        "source": "openadr3", "program": "feeder", "program_id": "feeder", "fetched_unix_s": time.time(),
        "events": [dict(cap_event("feeder", "evening cut", "2023-06-05T15:30:00Z", "PT2H", [CUT]), id=event_id)],
        "rejected": [], "rejected_total": 0, "polls_ok": 1, "polls_failed": 0, "last_error": ""}))
    file_summary, file_rows, _ = day(root, bin_dir, work, "file", sets + signals_config(vtn.url, "feeder", known))
    check_day(file_summary, file_rows, event_id)
    for key in ("sessions_fully_served_share", "energy_cost_eur", "energy_delivered_kwh"):
        print(f"day: {key}: VTN {vtn_summary[key]:.6g}, file {file_summary[key]:.6g}")
        check(abs(vtn_summary[key] - file_summary[key]) <= 1e-9 * max(1.0, abs(file_summary[key])),
              f"{key}: the VTN's day and the file's differ")

    # The report back of the last committed slot, read back from the VTN by the operator.
    r = run_signals(bin_dir, root, sets + signals_config(vtn.url, "feeder", sig), state=vtn_out / "state")
    check(f"reported slot {K1}:" in r.stderr, f"pev-signals reports slot {K1}: {r.stderr}")
    reports = vtn.ok("GET", "/reports")
    mine = [x for x in reports if x.get("reportName") == f"slot {K1}"]
    check(len(mine) == 1, f"one report of slot {K1}: {reports}")
    stations = [json.loads((vtn_out / "state" / f"station_{i}.json").read_text()) for i in range(8)]
    planned = sum(st["plans"][str(K1)][0] for st in stations)  # horizon K1's committed plan, slot K1
    printed = [vtn_rows[-1][f"station_{i}_kw"] for i in range(8)]  # day.csv: what was applied
    applied = sum(float(v) for v in printed)
    # day.csv prints 6 significant digits: the sum is known to half a last digit of each value.
    resolution = sum(0.5 * 10.0 ** decimal.Decimal(v).as_tuple().exponent for v in printed)
    values = {p["type"]: p["values"][0] for p in mine[0]["resources"][0]["intervals"][0]["payloads"]}
    check(abs(values["PLANNED_DEMAND"] - planned) <= 1e-9, f"planned {values} against plan.json's {planned}")
    check(abs(values["DEMAND"] - applied) <= resolution + 1e-9,
          f"applied {values} against day.csv's {applied} (printed to {resolution:.1e})")


def main_run(vtn, work, root, bin_dir):
    run_day_case(vtn, work, root, bin_dir)
