#!/usr/bin/env python3
"""pev-signals against a real OpenADR 3 VTN (openleadr-vtn 0.2.8 on its own PostgreSQL), one case per
run: oauth, down_up, bad_payloads, day (pev-sim --day), fleet_day (the real fleet, the cut announced mid-day). The operator creates the program and events through the
VTN's API. A missing VTN or PostgreSQL fails the case with the set-up command to run.
Usage: vtn_test.py CASE REPO_ROOT BIN_DIR (exit 0 on success, 1 with what failed)."""
import json
import pathlib
import shutil
import socket
import sys
import tempfile
import threading

from vtn_harness import Fail, Vtn, cap_event, run_signals, signals_config

CASE, ROOT, BIN = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
# docs/testing.md's table: each case's VTN takes base + 1 (PostgreSQL) and + 2 (the VTN), down_up's
# silent server base + 3. The four cases 31150..31189; fleet_day's VTN 31141..31142, beside the
# fleet's udpm ports 31130..31149 (vtn_fleet_day.py).
port = 31150
PORTS = {name: port + 10 * i for i, name in enumerate(["oauth", "down_up", "bad_payloads", "day"])}
PORTS["fleet_day"] = 31140


def check(ok, what):
    if not ok:
        raise Fail(what)


def read(path):
    return json.loads(pathlib.Path(path).read_text())


def poll(vtn_url, work, program="feeder", secret="pevsched-secret", extra=()):
    sig = work / "signal.json"
    r = run_signals(BIN, ROOT, signals_config(vtn_url, program, sig, secret, extra))
    check(r.returncode == 0, f"pev-signals exited {r.returncode}: {r.stderr}")
    return read(sig), r.stderr


def case_oauth(vtn, work):
    vtn.add_ven_user("pevsched", "pevsched-secret")
    vtn.add_program("feeder")
    f, err = poll(vtn.url, work, secret="wrong")
    check(f["polls_failed"] == 1 and f["polls_ok"] == 0, f"a refused token counts a failed poll: {f}")
    check(f["fetched_unix_s"] is None and f["events"] == [], "a refused token invents no signal")
    check("OAuth token: HTTP 4" in f["last_error"], f"the error names the token request: {f['last_error']}")
    check("no answer" in err and "OAuth token" in err, f"pev-signals says so: {err}")
    f, _ = poll(vtn.url, work)  # the right secret: the same file, now answered
    check(f["polls_ok"] == 1 and f["polls_failed"] == 1 and f["last_error"] == "", f"then a good poll: {f}")
    f, _ = poll(vtn.url, work, program="no-such-program")
    check("no program named 'no-such-program'" in f["last_error"], f"an unknown program is named: {f['last_error']}")


def silent_server(port):
    """Accepts connections and never answers: a VTN that hangs."""
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1", port))
    s.listen(8)
    held = []
    threading.Thread(target=lambda: [held.append(s.accept()) for _ in range(8)], daemon=True).start()
    return s


def case_down_up(vtn, work):
    vtn.add_ven_user("pevsched", "pevsched-secret")
    pid = vtn.add_program("feeder")
    vtn.add_event(cap_event(pid, "cut", "2023-06-05T15:30:00Z", "PT2H", [25]))
    good, _ = poll(vtn.url, work)
    check(good["polls_ok"] == 1 and len(good["events"]) == 1, f"the event is in force: {good}")
    vtn.stop()
    down, err = poll(vtn.url, work)
    check(down["polls_failed"] == 1 and down["events"] == good["events"], "a VTN down keeps the last good signal")
    check(down["fetched_unix_s"] == good["fetched_unix_s"], "and its age: the signal goes stale, not fresh")
    check(down["last_error"] != "", "the failure is said")
    server = silent_server(PORTS["down_up"] + 3)
    hung, err = poll(f"http://127.0.0.1:{PORTS['down_up'] + 3}", work, extra=["openadr.timeout_s=1"])
    server.close()
    check(hung["polls_failed"] == 2 and hung["events"] == good["events"], f"a hung VTN fails the poll: {hung}")
    check("timeout" in hung["last_error"] or "no answer within" in hung["last_error"],
          f"at the timeout: {hung['last_error']}")
    vtn.start()
    up, _ = poll(vtn.url, work)
    check(up["polls_ok"] == 2 and up["last_error"] == "", f"the VTN back up answers: {up}")
    check(up["fetched_unix_s"] > good["fetched_unix_s"], "and the signal is fresh again")


def case_bad_payloads(vtn, work):
    vtn.add_ven_user("pevsched", "pevsched-secret")
    pid = vtn.add_program("feeder")
    good = vtn.add_event(cap_event(pid, "good", "2023-06-05T15:30:00Z", "PT2H", [25]))
    # 50 more good ones, so the 55 events take two pages of the VTN's 50.
    fillers = [vtn.add_event(cap_event(pid, f"filler {i}", "2030-01-01T00:00:00Z", "PT15M", [100]))
               for i in range(50)]
    bad = {
        vtn.add_event(cap_event(pid, "negative", "2023-06-05T15:30:00Z", "PT1H", [-5])): "IMPORT_CAPACITY_LIMIT -5 kW",
        vtn.add_event(cap_event(pid, "simple", "2023-06-05T15:30:00Z", "PT1H", [1], payload_type="SIMPLE")):
            "unknown payload type 'SIMPLE'",
        vtn.add_event(cap_event(pid, "kva", "2023-06-05T15:30:00Z", "PT1H", [30], units="KVA")): "unknown units 'KVA'",
    }
    price = cap_event(pid, "price", "2023-06-05T15:30:00Z", "PT1H", [50.0], units=None, payload_type="PRICE")
    price["payloadDescriptors"][0].update({"units": "KWH", "currency": "EUR"})
    bad[vtn.add_event(price)] = "PRICE 50 EUR/kWh"
    status, answer = vtn.request("POST", "/events", cap_event(pid, "dur", "2023-06-05T15:30:00Z", "PT15", [5]))
    check(status in (400, 422), f"the VTN itself refuses a malformed duration: {status} {answer}")
    f, err = poll(vtn.url, work)
    check(sorted(e["id"] for e in f["events"]) == sorted([good] + fillers),
          f"the good events of both pages, and only they, are in force: {[e['id'] for e in f['events']]}")
    named = {r["id"]: r["why"] for r in f["rejected"]}
    check(f["rejected_total"] == len(bad), f"each bad event counted once: {f['rejected_total']}")
    for eid, words in bad.items():
        check(words in named.get(eid, ""), f"event {eid} refused for {words!r}: {named.get(eid)}")
        check(f"refused event {eid}: " in err, f"pev-signals names {eid}: {err}")
    before = next(e for e in f["events"] if e["id"] == good)
    edited = vtn.ok("GET", f"/events/{good}")
    edited["intervals"][0]["payloads"][0]["values"] = [-25]
    for key in ("id", "createdDateTime", "modificationDateTime"):
        edited.pop(key, None)
    vtn.ok("PUT", f"/events/{good}", edited)
    f, _ = poll(vtn.url, work)
    check(next(e for e in f["events"] if e["id"] == good) == before,
          "the good event's bad edit is refused and its last good version stays")
    check(any(r["id"] == good for r in f["rejected"]), "and the edit is named")


CASES = {"oauth": case_oauth, "down_up": case_down_up, "bad_payloads": case_bad_payloads}


def main():
    """The case's scratch directory goes when it passes; a failure keeps it and says where."""
    work = pathlib.Path(tempfile.mkdtemp(prefix=f"pev_vtn_{CASE}_"))
    try:
        if CASE in ("day", "fleet_day"):
            day = __import__(f"vtn_{CASE}")
            with Vtn(PORTS[CASE]) as vtn:
                day.main_run(vtn, work, ROOT, BIN)
        else:
            with Vtn(PORTS[CASE]) as vtn:
                CASES[CASE](vtn, work)
    except Fail as e:
        print(f"{CASE}: FAILED: {e} (its files are in {work})")
        return 1
    shutil.rmtree(work, ignore_errors=True)
    print(f"{CASE}: ok")
    return 0


sys.exit(main())
