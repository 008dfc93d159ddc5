"""A real-fleet day beside pev-signals, the cut announced mid-day
(docs/openadr.md "A signalled day of the real fleet"). tools/run_day.sh runs 8 pev-stations,
pev-grid and pev-benchmark on udpm (docs/testing.md's ports 31130-31149; the VTN's TCP ports
are 31141-31142) for slots K0..K1
(76..85 by default: 19:00-21:30 local, when the 8 stations' evening sessions overlap), pev-signals
polling the VTN beside it. Before horizon ANNOUNCE_AT (80) the operator creates an event through
the VTN's API cutting the cap from 60 to 10 kW over slots ANNOUNCE_AT.. (two hours); horizons
before it planned with the default cap, horizons from it on commit under the cut. The cut binds
(the fleet draws it whole in a cut slot, and a horizon before the announcement had planned more
there), so the checks are not vacuous. Then the same day with the cut known in advance from a
hand-written signal file. Both days: every horizon commits, 0 kW.slot over the signalled cap;
fully served and cost are printed side by side.
tools/bench/openadr_fleet_day.sh runs the same over a longer window, for more stations and at other
caps (PEV_FLEET_DAY=K0:K1:ANNOUNCE, PEV_FLEET_STATIONS, PEV_FLEET_CAPS=DEFAULT:CUT, and
PEV_FLEET_BUDGET=default for the shipped iteration budgets and horizon length instead of the
test's short ones). More than 8 stations put the whole fleet on the one port 31130
(lcm.agent_groups false), so the day stays inside the table's ports."""
import csv
import json
import os
import pathlib
import subprocess
import time

from vtn_harness import Fail, cap_event, signals_config

K0, K1, ANNOUNCE_AT = (int(v) for v in os.environ.get("PEV_FLEET_DAY", "76:85:80").split(":"))
DEFAULT, CUT = (float(v) for v in os.environ.get("PEV_FLEET_CAPS", "60:10").split(":"))
STATIONS = int(os.environ.get("PEV_FLEET_STATIONS", "8"))
SHORT_BUDGET = os.environ.get("PEV_FLEET_BUDGET", "test") != "default"
CUT_SLOTS = range(ANNOUNCE_AT, ANNOUNCE_AT + 8)
HERE = pathlib.Path(__file__).resolve().parent
SCALE = max(1, int(os.environ.get("PEV_TEST_TIME_SCALE", "1") or 1))


def check(ok, what):
    if not ok:
        raise Fail(what)


def slot_utc(k):
    """Slot k's UTC start: fleet.start is 2023-06-05T00:00 Amsterdam (CEST, UTC+2)."""
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(1685916000 + 900 * k))


def run_day(root, bin_dir, out, sets, env=None):
    port = 31130  # udpm 31130..31149: 8 stations and the grid (docs/testing.md's table)
    horizon_s, day_s = (120, 1800) if SHORT_BUDGET else (900, 4 * 3600)  # backstops, not assertions
    cmd = [root / "tools/run_day.sh", "--config", root / "config/fleet.yaml", "--from", K0, "--to", K1,
           "--out", out, "--port", port, "--round-timeout-ms", 20000, "--timeout-s", horizon_s * SCALE,
           "--no-plots", "--no-baselines", "--keep-logs", "all"] + sets
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=day_s * SCALE,
                       env=dict(os.environ, PEV_BIN_DIR=str(bin_dir), **(env or {})))
    check(r.returncode == 0, f"run_day.sh exited {r.returncode}: {r.stdout[-2000:]} {r.stderr[-2000:]}")
    summary = json.loads((out / "summary.json").read_text())
    return summary, list(csv.DictReader(open(out / "day.csv")))


def start_signals(bin_dir, root, sets, sig):
    """pev-signals polling until SIGTERM; back once its first poll is in the signal file. Its
    output goes to a file beside the signal file (a pipe nobody reads would fill and stop it)."""
    err = sig.with_suffix(".log")
    with open(err, "w") as log:
        proc = subprocess.Popen([str(bin_dir / "pev-signals"), "--config", str(root / "config/fleet.yaml"),
                                 "--polls", "0"] + sets, stdout=log, stderr=subprocess.STDOUT)
    for _ in range(600):
        if sig.exists() and json.loads(sig.read_text())["polls_ok"] >= 1:
            return proc
        if proc.poll() is not None:
            raise Fail(f"pev-signals exited {proc.returncode}: {err.read_text()[-2000:]}")
        time.sleep(0.1)
    proc.terminate()
    raise Fail("pev-signals had no answer from the VTN within 60 s")


def check_day(name, summary, rows, event_id):
    check(summary["horizons_committed"] == summary["horizons"] == K1 - K0 + 1, f"{name}: every horizon commits: {summary}")
    # 0 up to the rounding of a sum of 8 stations' powers at the cap: over 64..95 the day known in
    # advance came out 1.8e-15 kW.slot; the per-slot check below allows 1e-9 kW as well.
    check(summary["capacity_violation_kw_slots"] <= 1e-9, f"{name}: 0 kW.slot over the signalled cap: {summary}")
    for r in rows:
        k, p = int(r["slot"]), float(r["available_kw"])
        check(p == (CUT if k in CUT_SLOTS else DEFAULT), f"{name}: slot {k}: P(t) {p} is not the signal's")
        check(float(r["fleet_kw"]) <= p + 1e-9, f"{name}: slot {k}: the fleet drew {r['fleet_kw']} kW over {p}")
        check((r["signal_cap_source"], r["signal_cap_event"]) == (("event", event_id) if k in CUT_SLOTS else ("default", "")),
              f"{name}: slot {k}: the day records {r['signal_cap_source']} {r['signal_cap_event']}")


def check_horizons(out, event_id, announced_at):
    """Each horizon's plan.json: before the announcement the cut slots it covers had the default
    cap (nobody knew); from it on the event's cap, and the committed plan under it."""
    for k in range(K0, K1 + 1):
        plan = json.loads((out / "horizons" / str(k) / "plan.json").read_text())
        knew = k >= announced_at
        for t, p in enumerate(plan["available_kw"]):
            cut = k + t in CUT_SLOTS
            want = (CUT, "event", event_id) if cut and knew else (DEFAULT, "default", "")
            got = (p, plan["signal"]["cap_source"][t], plan["signal"]["cap_event"][t])
            check(got == want, f"horizon {k} slot {k + t}: {got}, expected {want}")
        drawn = sum(row[0] for row in plan["x_kw"])
        check(plan["committed"] and drawn <= plan["available_kw"][0] + 1e-9, f"horizon {k} commits {drawn} kW")


def check_binds(out, rows):
    """The cut is felt: the fleet draws it whole in some cut slot of the day, and some horizon
    before the announcement had planned more than it in a cut slot (it had to plan again)."""
    full = [int(r["slot"]) for r in rows if int(r["slot"]) in CUT_SLOTS and float(r["fleet_kw"]) >= CUT - 0.05]
    check(full, f"the cut of {CUT} kW never binds: the day draws less in every cut slot")
    over = []
    for k in range(K0, ANNOUNCE_AT):
        plan = json.loads((out / "horizons" / str(k) / "plan.json").read_text())
        for t in range(len(plan["available_kw"])):
            drawn = sum(row[t] for row in plan["x_kw"])
            if k + t in CUT_SLOTS and drawn > CUT + 1e-6:
                over.append((k, k + t, round(drawn, 3)))
    check(over, "no horizon before the announcement planned more than the cut in a cut slot")


def spy_announcement(bin_dir, out, k):
    """The start announcement of horizon k as pev-spy decodes it from the horizon's kept log."""
    log = out / "horizons" / str(k) / f"horizon_{k}.lcmlog"
    r = subprocess.run([str(bin_dir / "pev-spy"), str(log), "--decode", "PEV_HORIZON"], capture_output=True, text=True)
    check(r.returncode == 0, f"pev-spy on {log}: {r.stderr}")
    starts = [m["msg"] for m in map(json.loads, r.stdout.splitlines()) if m["msg"]["start"] == 1]
    check(starts, f"no start announcement in {log}")
    return starts[0]


def check_logs(bin_dir, out, event_id):
    """horizon_t carries the record: codes CAP_DEFAULT = 2 and CAP_EVENT = 1 (msgs/horizon_t.lcm)."""
    before, at = spy_announcement(bin_dir, out, ANNOUNCE_AT - 1), spy_announcement(bin_dir, out, ANNOUNCE_AT)
    check(before["num_events"] == 0 and set(before["cap_source"]) == {2}, f"horizon {ANNOUNCE_AT - 1}: {before}")
    check(at["event_id"] == [event_id], f"horizon {ANNOUNCE_AT}'s table names the cut: {at['event_id']}")
    want = [1 if ANNOUNCE_AT + t in CUT_SLOTS else 2 for t in range(at["slots"])]
    check(at["cap_source"] == want and at["cap_event"] == [0 if c == 1 else -1 for c in want],
          f"horizon {ANNOUNCE_AT}'s codes {at['cap_source']} {at['cap_event']}")


def late_day(vtn, work, root, bin_dir, fleet, pid):
    """The day with pev-signals polling the VTN, the cut created by the operator mid-day."""
    sig = work / "signal_vtn.json"
    sets = fleet + signals_config(vtn.url, "feeder", sig, extra=[f"openadr.default_cap_kw={DEFAULT:g}"])
    signals = start_signals(bin_dir, root, sets, sig)
    event = cap_event(pid, "evening cut", slot_utc(ANNOUNCE_AT), "PT2H", [CUT])
    env = {"PEV_ANNOUNCE_AT": str(ANNOUNCE_AT), "PEV_ANNOUNCE_VTN": vtn.url, "PEV_ANNOUNCE_TOKEN": vtn.token,
           "PEV_ANNOUNCE_EVENT": json.dumps(event), "PEV_ANNOUNCE_SIGNAL_FILE": str(sig)}
    out = work / "late"
    try:
        summary, rows = run_day(root, bin_dir, out, sets + ["--horizon-hook", HERE / "announce_hook.py"], env)
    finally:
        signals.terminate()
        signals.wait(timeout=30)
    announced = json.loads((out / "announced").read_text())
    check(announced["before_horizon"] == ANNOUNCE_AT, f"the cut was announced before horizon {announced}")
    return summary, rows, out, announced["event_id"]


def main_run(vtn, work, root, bin_dir):
    sessions = work / "s8.csv"
    subprocess.run([str(bin_dir / "pev-scenario"), "--config", str(root / "config/fleet.yaml"), "--set",
                    f"fleet.stations={STATIONS}", "--out", str(sessions)], check=True, capture_output=True)
    short = ["fleet.slots=16", "termination.max_iterations=300", "dynamics.dt=0.01"] if SHORT_BUDGET else []
    one_port = ["lcm.agent_groups=false"] if STATIONS > 8 else []  # 2 (n + 1) + 2 ports would leave the range
    fleet = [a for s in [f"fleet.stations={STATIONS}", f"fleet.sessions_file={sessions}"] + short + one_port
             for a in ("--set", s)]
    vtn.add_ven_user("pevsched", "pevsched-secret")
    pid = vtn.add_program("feeder")
    late, late_rows, late_out, event_id = late_day(vtn, work, root, bin_dir, fleet, pid)
    check_day("announced mid-day", late, late_rows, event_id)
    check_horizons(late_out, event_id, ANNOUNCE_AT)
    check_binds(late_out, late_rows)
    check_logs(bin_dir, late_out, event_id)

    known = work / "signal_file.json"  # the cut known in advance, written by hand
    known.write_text(json.dumps({
        "source": "openadr3", "program": "feeder", "program_id": pid, "fetched_unix_s": time.time(),
        "events": [dict(cap_event(pid, "evening cut", slot_utc(ANNOUNCE_AT), "PT2H", [CUT]), id=event_id)],
        "rejected": [], "rejected_total": 0, "polls_ok": 1, "polls_failed": 0, "last_error": ""}))
    # Nobody refreshes this file: never stale within the day (the cut is known, not fetched).
    ahead_sets = signals_config(vtn.url, "feeder", known,
                                extra=["openadr.stale_after_s=86400", f"openadr.default_cap_kw={DEFAULT:g}"])
    ahead, ahead_rows = run_day(root, bin_dir, work / "ahead", fleet + ahead_sets)
    check_day("known in advance", ahead, ahead_rows, event_id)
    check_horizons(work / "ahead", event_id, K0)
    for key in ("sessions_fully_served_share", "energy_cost_eur", "energy_delivered_kwh", "capacity_violation_kw_slots"):
        print(f"fleet day {K0}..{K1}, cut from {ANNOUNCE_AT}: {key}: announced mid-day {late[key]:.6g}, "
              f"known in advance {ahead[key]:.6g}")
