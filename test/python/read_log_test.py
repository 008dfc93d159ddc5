#!/usr/bin/env python3
"""The generated Python package (build/python/pev) imports under tools/setup.sh's venv and
decodes a real fleet log with LCM's own Python EventLog. One horizon of an 8-station fleet is
recorded here on udpm (docs/testing.md "Tests": ports 26600-26699); what Python decodes is checked against
what the C++ processes wrote beside the log (plan.json, grid.json, benchmark.json) and against
Σ a_i x_i + s = P, and tools/examples/read_log.py runs on it. Every gradient, every agent's
problem and the benchmark are also decoded here by a plain struct.unpack of LCM's log and wire
formats (independent of the generated module and of read_log.py): every iteration up to the
grid's last must be complete in the log, and read_log's gradients and gaps must be those. The
horizon runs under a hand-written OpenADR 3 signal file, and the announcement's signal record
must say, slot by slot, what plan.json says.

Usage (ctest): .venv/bin/python read_log_test.py SOURCE_DIR BIN_DIR PYTHON_DIR
Exit 0 when every check holds, 1 naming each failed check."""
import collections
import json
import os
import pathlib
import shutil
import struct
import subprocess
import sys
import tempfile
import time

source, bin_dir, python_dir = (pathlib.Path(a) for a in sys.argv[1:4])
os.environ["PEV_PYTHON_DIR"] = str(python_dir)
sys.path.insert(0, str(source / "tools" / "examples"))
import read_log  # noqa: E402  (imports lcm and pev: the import test itself)
from read_log import lcm, pev  # noqa: E402

# docs/security.md and src/transport/auth_envelope.hpp: every authenticated message ends with
# blob | nonce (16) | seq (8) | utime (8) | sender (4) | epoch (4) | kind (4) | blob size (4) | "PVA2",
# big-endian; kind 1: a blob of (receiver (4), tag (16)) entries, kind 2: signature (64),
# revoked count (4) and that many ids (4 each). Read here from the spec, not from the code.
TAIL = struct.Struct(">16sqqiIII4s")
MAC_ENTRY_BYTES, SIGNATURE_BYTES = 20, 64


def trailer_bytes(data):
    """The length of a well-formed trailer at the end of `data`, or None."""
    if len(data) < TAIL.size:
        return None
    _, _, _, _, _, kind, blob, magic = TAIL.unpack_from(data, len(data) - TAIL.size)
    if magic != b"PVA2" or blob + TAIL.size > len(data):
        return None
    start = len(data) - TAIL.size - blob
    if kind == 1 and blob % MAC_ENTRY_BYTES == 0 and blob > 0:
        return blob + TAIL.size
    if kind == 2 and blob >= SIGNATURE_BYTES + 4:
        (revoked,) = struct.unpack_from(">I", data, start + SIGNATURE_BYTES)
        return blob + TAIL.size if blob == SIGNATURE_BYTES + 4 + 4 * revoked else None
    return None


port = 26600
scale = max(1, int(os.environ.get("PEV_TEST_TIME_SCALE", "1") or 1))
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print(f"FAIL: {what}")


# --- An independent decoder: LCM's log file and wire formats by hand (big-endian; a nested
# struct carries no fingerprint), for the fields the checks need. ---
LOG_SYNC = 0xEDA1DA01


def log_events(path):
    """(channel, data) of every event: sync u32, event number i64, utime i64, channel length
    i32, data length i32, channel, data."""
    blob = pathlib.Path(path).read_bytes()
    at = 0
    while at < len(blob):
        sync, _, _, clen, dlen = struct.unpack_from(">IqqII", blob, at)
        if sync != LOG_SYNC:
            raise ValueError(f"no LCM sync word at byte {at}")
        at += 28
        channel = blob[at:at + clen].decode()
        at += clen
        yield channel, blob[at:at + dlen]
        at += dlen


class Wire:
    """A cursor over one message's bytes, past its fingerprint."""

    def __init__(self, data):
        self.data, self.at = data, 8

    def many(self, kind, n):
        values = struct.unpack_from(f">{n}{kind}", self.data, self.at)
        self.at += struct.calcsize(f">{n}{kind}")
        return list(values)

    def one(self, kind):
        return self.many(kind, 1)[0]

    def header(self):
        fleet, horizon = self.many("q", 2)
        sender, iteration = self.many("i", 2)
        return {"fleet_id": fleet, "horizon_id": horizon, "sender_id": sender, "iteration": iteration,
                "seq": self.one("q")}


def decode_gradient(data):
    """gradient_t (msgs/gradient_t.lcm) in full; `end` is where its payload ends."""
    w = Wire(data)
    g = {"header": w.header()}
    g["slots"], n = w.one("i"), w.one("i")
    g["z"], g["x"] = w.many("d", n), w.many("d", n)
    g["f"] = w.one("d")
    spread = w.one("i")
    w.many("d", 2 * spread)
    w.one("b")
    w.many("B", w.one("i"))  # criterion: its length with the NUL, then the bytes
    echoes = w.one("i")
    w.many("i", echoes)
    w.many("d", echoes * n)
    g["end"] = w.at
    return g


def decode_problem(data):
    """agent_problem_t's header, active and x0 (what a lean gradient's full x needs)."""
    w = Wire(data)
    header = w.header()
    w.one("b")
    slots = w.one("i")
    w.one("d")
    return header["sender_id"], w.many("b", slots), w.many("d", slots)


def decode_horizon(data):
    """horizon_t (msgs/horizon_t.lcm) in full: P(t), start, present and the signal record; `end`
    is where its payload ends."""
    w = Wire(data)
    h = {"header": w.header()}
    slots = w.one("i")
    h["available_kw"] = w.many("d", slots)
    w.one("q")
    stations = w.one("i")
    w.one("q")
    h["start"] = w.one("b")
    h["present"] = w.many("b", stations)
    h["signal_stale"] = w.one("b")
    h["cap_source"], h["cap_event"], h["price_event"] = w.many("b", slots), w.many("h", slots), w.many("h", slots)
    h["signal_cap_kw"], h["grid_price"] = w.many("d", slots), w.many("d", slots)
    h["event_id"] = [bytes(w.many("B", w.one("i"))[:-1]).decode() for _ in range(w.one("h"))]
    h["end"] = w.at
    return h


def decode_benchmark(data):
    w = Wire(data)
    w.header()
    slots, agents = w.one("i"), w.one("i")
    w.one("d")
    return [w.many("d", slots) for _ in range(agents)]


def decode_log(path):
    """Every gradient by (iteration, sender), each copy of it (repeats carry the same state);
    every agent's (active, x0); the benchmark's x*; the start announcement. Counts the gradients
    and announcements whose bytes are not their payload and a well-formed trailer."""
    gradients, problems, x_star, bad_length = collections.defaultdict(list), {}, None, 0
    announcement = None
    for channel, data in log_events(path):
        if channel == "PEV_HORIZON":
            a = decode_horizon(data)
            bad_length += trailer_bytes(data) is None or a["end"] + trailer_bytes(data) != len(data)
            if a["start"] == 1:
                announcement = a
        elif channel == "PEV_GRADIENT":
            g = decode_gradient(data)
            bad_length += trailer_bytes(data) is None or g["end"] + trailer_bytes(data) != len(data)
            gradients[(g["header"]["iteration"], g["header"]["sender_id"])].append(g)
        elif channel == "PEV_PROBLEM":
            sender, active, x0 = decode_problem(data)
            problems[sender] = (active, x0)
        elif channel == "PEV_BENCHMARK":
            x_star = decode_benchmark(data)
    return gradients, problems, x_star, bad_length, announcement


def full_x(problem, lean_x):
    """x on every slot from a lean gradient's active-slot values: x0 elsewhere."""
    active, x = problem
    values = iter(lean_x)
    return [next(values) if a else v for a, v in zip(active, x)]


CAP_NAMES = {0: "file", 1: "event", 2: "default", 3: "safe"}  # msgs/horizon_t.lcm's CAP_* codes


def check_signal_record(plain, module):
    """The start announcement's signal record, by the plain decode, against the generated
    module's and against plan.json's record by name (docs/openadr.md "The signal path")."""
    check(plain is not None, "no start announcement (horizon_t, start = 1) in the log")
    if plain is None:
        return
    fields = ("cap_source", "cap_event", "price_event", "signal_cap_kw", "grid_price", "event_id")
    check([plain[f] for f in fields] + [plain["signal_stale"]] ==
          [list(getattr(module, f)) for f in fields] + [module.signal_stale],
          "the generated module decodes the signal record differently")
    signal = plan_json.get("signal")
    check(signal is not None, "plan.json has no signal record: the horizon was not signalled")
    if signal is None:
        return
    ids = plain["event_id"]
    by_name = {"stale": bool(plain["signal_stale"]), "cap_source": [CAP_NAMES[c] for c in plain["cap_source"]],
               "cap_event": [ids[i] if i >= 0 else "" for i in plain["cap_event"]],
               "price_event": [ids[i] if i >= 0 else "" for i in plain["price_event"]]}
    check(by_name == signal, f"horizon_t's signal record {by_name} is not plan.json's {signal}")
    check(len(ids) == len(set(ids)), f"an event named twice in the table: {ids}")


def independent_checks(log, h, k_end, printed):
    """read_log's decode and gaps against decode_log's, for every iteration of the log;
    `printed`: (iteration, gap) lines read_log.py printed."""
    gradients, problems, x_star, bad_length, announcement = decode_log(log)
    check(bad_length == 0, f"{bad_length} gradients or horizons are not exactly payload + trailer by the plain decode")
    check_signal_record(announcement, h.announcement)
    check(x_star is not None, "no benchmark_t on PEV_BENCHMARK")
    agents = len(x_star or [])
    check(agents == 9, f"benchmark_t has {agents} agents, 9 expected")
    missing = [(k, i) for k in range(k_end + 1) for i in range(agents) if (k, i) not in gradients]
    check(not missing, f"{len(missing)} gradients of iterations 0..{k_end} not in the log: {missing[:5]}")
    differing = [key for key, copies in gradients.items()
                 if any((c["x"], c["z"], c["f"]) != (copies[0]["x"], copies[0]["z"], copies[0]["f"]) for c in copies)]
    check(not differing, f"copies of one gradient differ: {differing[:5]}")
    by_module = {(k, i): m for k, heard in h.gradients.items() for i, m in heard.items()}
    check(set(by_module) == set(gradients), f"read_log has {len(by_module)} (iteration, sender) gradients, "
          f"the plain decode {len(gradients)}")
    wrong = [key for key, m in by_module.items() if key in gradients and
             (list(m.x), list(m.z), m.f) != (gradients[key][0]["x"], gradients[key][0]["z"], gradients[key][0]["f"])]
    check(not wrong, f"{len(wrong)} gradients decode differently in read_log: {wrong[:5]}")
    if missing or x_star is None or len(problems) < agents:
        check(len(problems) >= agents, f"only {len(problems)} agent problems in the log")
        return
    gaps = {}
    for k in sorted({k for k, _ in gradients}):
        if all((k, i) in gradients for i in range(agents)):
            gaps[k] = max(abs(a - b) for i in range(agents)
                          for a, b in zip(full_x(problems[i], gradients[(k, i)][0]["x"]), x_star[i]))
    check(dict(h.gaps()) == gaps, f"read_log's gaps differ from the plain decode's at iterations "
          f"{sorted(k for k in gaps if dict(h.gaps()).get(k) != gaps[k])[:5]}")
    off = [(k, g) for k, g in printed if k not in gaps or abs(g - gaps[k]) > 5e-7]
    check(printed and not off, f"read_log.py printed {len(printed)} gap lines, {len(off)} off the plain decode: {off[:3]}")


def signal_file(path):
    """A signal file as pev-signals writes it (docs/openadr.md), written here: horizon 64 starts
    at 16:00 CEST (14:00Z); a 45 kW cap over slots 66..69 and a PRICE over 68..71, so the record
    has event, default and price slots and two events in its table."""
    def event(eid, start, payload, units, value):
        descriptor = {"objectType": "EVENT_PAYLOAD_DESCRIPTOR", "payloadType": payload, "units": units}
        if payload == "PRICE":
            descriptor["currency"] = "EUR"
        return {"id": eid, "objectType": "EVENT", "programID": "p1", "eventName": eid,
                "intervalPeriod": {"start": start, "duration": "PT1H"}, "payloadDescriptors": [descriptor],
                "intervals": [{"id": 0, "payloads": [{"type": payload, "values": [value]}]}]}
    path.write_text(json.dumps({
        "source": "openadr3", "program": "feeder", "program_id": "p1", "fetched_unix_s": time.time(),
        "events": [event("cut-66", "2023-06-05T14:30:00Z", "IMPORT_CAPACITY_LIMIT", "KW", 45.0),
                   event("price-68", "2023-06-05T15:00:00Z", "PRICE", "KWH", 0.31)],
        "rejected": [], "rejected_total": 0, "polls_ok": 1, "polls_failed": 0, "last_error": ""}))
    return ["--set", "grid.signals=openadr3", "--set", "openadr.url=http://127.0.0.1:9", "--set",
            "openadr.program=feeder", "--set", "openadr.client_id=pevsched", "--set", "openadr.client_secret=x",
            "--set", f"openadr.signal_file={path}", "--set", "openadr.default_cap_kw=150", "--set",
            "openadr.safe_cap_kw=60", "--set", "openadr.stale_after_s=3600"]


tmp = pathlib.Path(tempfile.mkdtemp(prefix="pev_python_"))
try:
    out = tmp / "fleet"
    signal_sets = signal_file(tmp / "signal.json")
    run = subprocess.run(
        [str(source / "tools" / "run_horizon.sh"), "--config", str(source / "config" / "fleet.yaml"),
         "--out", str(out), "--port", str(port), "--timeout-s", str(240 * scale), "--no-plots",
         "--log", "full",  # every iteration: the test checks each one
         "--round-timeout-ms", "20000", "--set", "fleet.stations=8", "--set", "fleet.sessions_file=\"\"",
         "--set", "termination.max_iterations=80"] + signal_sets,
        env=dict(os.environ, PEV_BIN_DIR=str(bin_dir)), capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"run_horizon.sh exited {run.returncode}:\n{run.stdout}\n{run.stderr}")
    log = next(out.glob("*.lcmlog"))
    grid = json.loads((out / "grid.json").read_text())
    plan_json = json.loads((out / "plan.json").read_text())
    bench_json = json.loads((out / "benchmark.json").read_text())

    h = read_log.read(log, keep_raw=True)
    # Everything in the log is one of our types, bar LCM's own self-test.
    check(set(h.unknown) <= {"LCM_SELF_TEST"}, f"events of no pev type on {dict(h.unknown)}")
    check(len(h.raw) > 100, f"only {len(h.raw)} messages decoded")
    # decode() used the LCM payload and nothing else: re-encoding gives back exactly the bytes
    # before the trailer, whatever its type.
    bad_trailer = [type(m).__name__ for data, m in h.raw
                   if len(data) - len(m.encode()) != trailer_bytes(data) or not data.startswith(m.encode())]
    check(not bad_trailer, f"{len(bad_trailer)} messages not payload + a well-formed trailer: {bad_trailer[:5]}")

    plan = h.committed_plan()
    check(plan is not None and grid["committed"], "no committed plan in the log, or the grid did not commit")
    if plan is not None:
        check(plan.stations == 8 and len(plan.x) == 8, f"plan has {plan.stations} stations, 8 expected")
        worst = max(abs(a - b) for xs, js in zip(plan.x, plan_json["x_kw"]) for a, b in zip(xs, js))
        check(worst <= 1e-12, f"plan_t.x differs from plan.json's x_kw by {worst}")
        worst = max(abs(a - b) for a, b in zip(plan.s, plan_json["s_kw"]))
        check(worst <= 1e-12, f"plan_t.s differs from plan.json's s_kw by {worst}")
        p = h.announcement.available_kw
        check(list(p) == plan_json["available_kw"], "horizon_t.available_kw differs from plan.json's")
        # Σ a_i x_i + s = P on every slot (docs/fleet.md "Fleet (one horizon over LCM)"), from decoded values alone.
        imbalance = max(abs(sum(h.problems[i].a * plan.x[i][t] for i in range(plan.stations)) + plan.s[t] - p[t])
                        for t in range(plan.slots))
        check(imbalance <= 1e-9 * max(p), f"Σ a x + s - P reaches {imbalance} kW")

    b = h.benchmark
    check(b is not None and b.f_star == bench_json["f_star"], "benchmark_t.f_star is not benchmark.json's")
    gaps = dict(h.gaps())
    k_end = grid["termination"]["iteration"]
    check(k_end in gaps, f"no complete iteration {k_end} (the grid's last) in the log")
    if k_end in gaps:
        # The grid computed this gap in C++ from its own state; Python from the gradients.
        check(abs(gaps[k_end] - grid["negotiated_x_gap_inf_kw"]) <= 1e-9,
              f"gap at iteration {k_end}: {gaps[k_end]} from the log, {grid['negotiated_x_gap_inf_kw']} by the grid")

    png = tmp / "z.png"
    example = subprocess.run([sys.executable, str(source / "tools" / "examples" / "read_log.py"), str(log),
                              "--station", "0", "--png", str(png), "--every", "10"],
                             capture_output=True, text=True)
    check(example.returncode == 0, f"read_log.py exited {example.returncode}: {example.stderr}")
    check(example.stdout.startswith("committed plan of horizon"), f"read_log.py printed {example.stdout[:200]!r}")
    lines = [line.split() for line in example.stdout.splitlines() if line.startswith(" iteration")]
    independent_checks(log, h, k_end, [(int(f[1]), float(f[2])) for f in lines])
    last = lines[-1]
    check(int(last[1]) == max(gaps) and abs(float(last[2]) - gaps[max(gaps)]) <= 1e-6,
          f"read_log.py's last gap line {last} is not iteration {max(gaps)}: {gaps[max(gaps)]:.6f}")
    check(png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", "read_log.py wrote no PNG")

    # --every counts iterations: on a lean copy of the log (every 20th iteration's gradients and
    # the last 3, as pev-logger --lean 20 --lean-tail 3 keeps them; written here event by event)
    # it prints the iterations the full log prints at that stride.
    last_k = max(h.gradients)
    lean = tmp / "lean.lcmlog"
    writer = lcm.EventLog(str(lean), "w", overwrite=True)
    for event in lcm.EventLog(str(log), "r"):
        if event.data[:8] == pev.gradient_t._get_packed_fingerprint():
            k = pev.gradient_t.decode(event.data).header.iteration
            if k % 20 != 0 and k < last_k - 2:
                continue
        writer.write_event(event.timestamp, event.channel, event.data)
    writer.close()

    def printed(path, every):
        r = subprocess.run([sys.executable, str(source / "tools" / "examples" / "read_log.py"), str(path),
                            "--station", "0", "--png", str(tmp / "z2.png"), "--every", str(every)],
                           capture_output=True, text=True)
        check(r.returncode == 0, f"read_log.py {path.name} exited {r.returncode}: {r.stderr}")
        return [int(line.split()[1]) for line in r.stdout.splitlines() if line.startswith(" iteration")]

    def complete(path):  # iterations every agent's gradient reached, by the plain decode
        by_k = collections.Counter(k for k, _ in decode_log(path)[0])
        return sorted(k for k, n in by_k.items() if n == 9)

    full_k, lean_k = printed(log, 40), printed(lean, 40)
    lean_complete, full_complete = complete(lean), complete(log)
    check(lean_complete[:3] == [0, 20, 40], f"the lean copy keeps iterations {lean_complete[:4]}...")
    expected = [k for k in full_complete if k % 40 == 0 and k != full_complete[-1]] + [full_complete[-1]]
    check(full_k == expected, f"read_log.py --every 40 on the full log printed {full_k}, expected {expected}")
    check(lean_k == full_k, f"read_log.py --every 40 on the lean log printed {lean_k}, the full log {full_k}")
finally:
    shutil.rmtree(tmp, ignore_errors=True)

print(f"{len(failures)} failed checks" if failures else "every check holds")
sys.exit(1 if failures else 0)
