#!/usr/bin/env python3
"""What pev-signals' polling costs a horizon (docs/openadr.md "Not built yet" had it unmeasured;
issue 22's target: < 1 % of a horizon's wall time). Printed, not asserted.

PAIRS pairs of one horizon of the default fleet (tools/run_horizon.sh, real processes on udpm,
grid.signals: openadr3 reading a signal file), in alternating order: `polling` with pev-signals
polling a real openleadr-vtn (test/openadr/vtn_harness.py: its own PostgreSQL) every INTERVAL s
while the horizon runs, `idle` with the same VTN up and nobody polling. Per run: the horizon's
wall time and the CPU seconds of every process of the horizon; for `polling` also pev-signals'
own CPU (not its start-up) and the VTN's and its PostgreSQL's while the horizon ran (the poll's whole cost on this
host, which a real deployment pays on the VTN's). Ratios polling/idle of the medians, and the
poll's CPU as a share of the horizon's.

  tools/bench/signals_poll_cost.py [--pairs P] [--interval S] [--stations N] [--iterations I] [--port P]

Ports: the fleet udpm P.. (2N + 4 of them; P = 31130 and N = 8 by default: 31130-31149, the rows
of OpenAdrVtn.fleet_day in docs/testing.md, so do not run both at once), the VTN TCP P + 11 and
P + 12. A larger fleet needs --port outside every test's row."""
import argparse
import json
import os
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "test" / "openadr"))
from vtn_harness import Vtn, cap_event, run_signals, signals_config  # noqa: E402

BIN = pathlib.Path(os.environ.get("PEV_BIN_DIR", ROOT / "build" / "bin"))
TICK = os.sysconf("SC_CLK_TCK")
PORT = 31130


def proc_cpu_s(pids):
    """utime + stime of the given processes and their reaped children (/proc/PID/stat)."""
    total = 0
    for pid in pids:
        try:
            fields = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += sum(int(f) for f in fields[11:15])  # utime stime cutime cstime
        except (OSError, IndexError):
            pass
    return total / TICK


def postgres_pids(pgdata):
    pids = []
    for d in pathlib.Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if str(pgdata) in (d / "cmdline").read_bytes().decode(errors="replace") or \
                        (d / "cwd").resolve() == pathlib.Path(pgdata):
                    pids.append(int(d.name))
            except OSError:
                pass
    return pids


def horizon(out, sets):
    """One horizon; its wall seconds and the CPU seconds of everything it started."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    r = subprocess.run([str(ROOT / "tools/run_horizon.sh"), "--out", str(out), "--port", str(PORT),
                        "--timeout-s", "3600", "--no-plots"] + sets,
                       env=dict(os.environ, PEV_BIN_DIR=str(BIN)), capture_output=True, text=True)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit(f"run_horizon.sh exited {r.returncode}: {r.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    summary = json.loads((out / "summary.json").read_text())
    return wall, cpu, summary.get("iterations")


def polling_run(out, sets, signal_sets, vtn_pids):
    signals = subprocess.Popen([str(BIN / "pev-signals"), "--config", str(ROOT / "config/fleet.yaml"), "--polls", "0"]
                               + signal_sets, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.5)  # its first poll in, so every run polls throughout
    # Its CPU while the horizon ran, not its start-up (read once, before the horizon).
    sig_before, vtn_before = proc_cpu_s([signals.pid]), proc_cpu_s(vtn_pids)
    wall, cpu, iterations = horizon(out, sets)
    sig_cpu, vtn_cpu = proc_cpu_s([signals.pid]) - sig_before, proc_cpu_s(vtn_pids) - vtn_before
    signals.terminate()
    signals.wait()
    return wall, cpu, iterations, sig_cpu, vtn_cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--interval", type=float, default=1.0, help="pev-signals' poll interval (the default is 30 s)")
    ap.add_argument("--stations", type=int, default=8)
    ap.add_argument("--iterations", type=int, default=1000)
    ap.add_argument("--port", type=int, default=31130)
    a = ap.parse_args()
    global PORT
    PORT = a.port
    work = pathlib.Path(tempfile.mkdtemp(prefix="pev_poll_cost_"))
    with Vtn(a.port + 10) as vtn:
        vtn.add_ven_user("pevsched", "pevsched-secret")
        pid = vtn.add_program("feeder")
        for i in range(20):  # a program with a day of events: 20 caps, one page
            vtn.add_event(cap_event(pid, f"cut {i}", f"2023-06-05T{i:02d}:00:00Z", "PT30M", [50 + i]))
        sig = work / "signal.json"
        signal_sets = signals_config(vtn.url, "feeder", sig, extra=[f"openadr.poll_interval_s={a.interval}",
                                                                     "openadr.stale_after_s=86400"])
        if run_signals(BIN, ROOT, signal_sets).returncode != 0:
            sys.exit("pev-signals' first poll failed")
        sets = signal_sets + ["--set", f"termination.max_iterations={a.iterations}", "--set", f"fleet.stations={a.stations}"]
        if a.stations != 40:
            sets += ["--set", 'fleet.sessions_file=""']
        vtn_pids = [vtn.proc.pid] + postgres_pids(vtn.pgdata)
        horizon(work / "warm-up", sets)  # untimed: a run's first horizon (always polling) came out 1.3-1.4x its pair
        rows = []
        print(f"{'run':<8} {'wall_s':>8} {'cpu_s':>8} {'iter':>6} {'signals_cpu_s':>14} {'vtn_pg_cpu_s':>13}")
        for p in range(a.pairs):
            for kind in (("polling", "idle") if p % 2 == 0 else ("idle", "polling")):
                out = work / f"{p}-{kind}"
                if kind == "polling":
                    wall, cpu, it, sig_cpu, vtn_cpu = polling_run(out, sets, signal_sets, vtn_pids)
                else:
                    (wall, cpu, it), sig_cpu, vtn_cpu = horizon(out, sets), 0.0, 0.0
                rows.append((kind, wall, cpu, sig_cpu, vtn_cpu))
                print(f"{kind:<8} {wall:8.2f} {cpu:8.2f} {it!s:>6} {sig_cpu:14.3f} {vtn_cpu:13.3f}", flush=True)
        polls = json.loads(sig.read_text())
    med = lambda kind, col: statistics.median(r[col] for r in rows if r[0] == kind)  # noqa: E731
    pair_ratios = [rows[i + j][1] / rows[i + 1 - j][1] for i in range(0, len(rows), 2)
                   for j in (0, 1) if rows[i + j][0] == "polling"]
    print(f"polls answered {polls['polls_ok']}, failed {polls['polls_failed']} (interval {a.interval} s)")
    print(f"median wall  polling/idle = {med('polling', 1) / med('idle', 1):.4f}"
          f"  (per pair: {', '.join(f'{x:.3f}' for x in pair_ratios)})")
    print(f"median horizon CPU polling/idle = {med('polling', 2) / med('idle', 2):.4f}")
    poll_cpu = med("polling", 3) + med("polling", 4)
    print(f"poll CPU (pev-signals + VTN + PostgreSQL) / horizon CPU = {poll_cpu / med('idle', 2):.5f}"
          f"  (pev-signals alone {med('polling', 3) / med('idle', 2):.5f})")


if __name__ == "__main__":
    main()
