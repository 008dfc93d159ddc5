#!/usr/bin/env python3
"""Commit to accepted TxProfile at N chargers (docs/benchmarks.md "OCPP commit latency").

Starts N pev-charger endpoints (security profile 1 on loopback, one per station, ports
BASE..BASE+N-1), one simulator process with N charge points (alternating 1.6 and 2.0.1) that boot,
plug in and wait for two TxProfiles; once every first profile is in, writes every station's next
commit file at once and reports the time until the last charge point logged its second accepted
TxProfile, and each endpoint's idle CPU and RSS before that commit.

    .venv/bin/python tools/bench/ocpp_commit_latency.py BUILD_BIN_DIR [--chargers 40] [--base-port 31200]
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

PASSWORD = "sixteen-chars-pw-123"
T0 = 1798761600


def commit(path, x):
    tmp = str(path) + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"start_utc": T0, "slot_seconds": 900, "x_kw": x}, f)
    os.replace(tmp, path)


def cpu_rss(pid):
    stat = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    ticks = int(stat[11]) + int(stat[12])  # utime + stime
    rss_kb = next(int(l.split()[1]) for l in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines()
                  if l.startswith("VmRSS"))
    return ticks / os.sysconf("SC_CLK_TCK"), rss_kb


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bin")
    ap.add_argument("--chargers", type=int, default=40)
    ap.add_argument("--base-port", type=int, default=31200)
    ap.add_argument("--idle-s", type=float, default=30.0)
    a = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parents[2]
    work = pathlib.Path(tempfile.mkdtemp(prefix="pevsched_ocpp_bench_"))
    (work / "pw").write_text(PASSWORD + "\n")
    procs, cps = [], []
    for i in range(a.chargers):
        state = work / f"s{i}"
        state.mkdir()
        (work / f"c{i}.yaml").write_text(f"ocpp:\n  port: {a.base_port + i}\n  charge_point_id: CP{i}\n  station: {i}\n"
                                         f"  password_file: pw\n  safe_share_kw: 3.7\n  security_profile: 1\n")
        commit(state / f"commit_{i}.json", [7.0] * 96)
        procs.append(subprocess.Popen([f"{a.bin}/pev-charger", "--config", str(work / f"c{i}.yaml"), "--state-dir",
                                       str(state)], stderr=subprocess.DEVNULL))
        cps.append({"id": f"CP{i}", "password": PASSWORD, "version": "1.6" if i % 2 == 0 else "2.0.1",
                    "url": f"ws://127.0.0.1:{a.base_port + i}",
                    "steps": ["boot", {"plug": {"t": 0, "meter_wh": 0}}, {"wait_profile": 60}, {"wait_profile": 60}]})
    time.sleep(1.0)
    spec = work / "spec.json"
    spec.write_text(json.dumps({"t0_utc": T0, "charge_points": cps}))
    log = work / "log.json"
    sim = subprocess.Popen([sys.executable, str(root / "tools/ocpp/charge_point_sim.py"), "--spec", str(spec),
                            "--log", str(log)])
    # Wait until every endpoint has had its first TxProfile accepted (its counters say so).
    def accepted(i):
        try:
            return json.loads((work / f"s{i}" / f"charger_{i}.counters.json").read_text())["profiles_accepted"]
        except (OSError, ValueError, KeyError):
            return 0
    while not all(accepted(i) >= 1 for i in range(a.chargers)):
        time.sleep(0.2)
    before = [cpu_rss(p.pid) for p in procs]
    time.sleep(a.idle_s)
    after = [cpu_rss(p.pid) for p in procs]
    t_commit = time.time()
    for i in range(a.chargers):
        commit(work / f"s{i}" / f"commit_{i}.json", [5.0] * 96)
    sim.wait()
    for p in procs:
        p.terminate()
        p.wait()
    events = json.loads(log.read_text())["charge_points"]
    latest = []
    for cp in events:
        tx = [e for e in cp["events"] if e["dir"] == "profile" and e["purpose"] == "TxProfile" and e["status"] == "Accepted"]
        latest.append(tx[1]["wall"] - t_commit if len(tx) >= 2 else float("inf"))
    idle_cpu = [(b2[0] - b1[0]) / a.idle_s for b1, b2 in zip(before, after)]
    print(json.dumps({"chargers": a.chargers, "commit_to_last_accepted_s": max(latest),
                      "commit_to_median_accepted_s": sorted(latest)[len(latest) // 2],
                      "idle_cpu_fraction_max": max(idle_cpu), "idle_cpu_fraction_mean": sum(idle_cpu) / len(idle_cpu),
                      "rss_kb_max": max(r for _, r in after), "rss_kb_mean": sum(r for _, r in after) / len(after),
                      "idle_s": a.idle_s}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
