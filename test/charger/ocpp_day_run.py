"""What the OCPP day tests share (ocpp_day_test.py, ocpp_ignore_day_test.py): their failures
list, the step runner, and the one run_day.sh command of an OCPP day on this test's ports."""
import subprocess
import time

failures = []
# A small iteration budget keeps the window short on a shared machine (pev-sim's kernel
# reproduces the fleet's bit for bit, whatever the budget); the 60 s round time-out keeps a
# loaded machine from timing rounds out, which would part the fleet from pev-sim.
BUDGET = ["--set", "termination.max_iterations=300", "--set", "fleet.warm_max_iterations=100"]


def check(ok, what):
    if not ok:
        failures.append(what)


def run(cmd, env, tag):
    started = time.time()
    r = subprocess.run([str(c) for c in cmd], env=env, capture_output=True, text=True)
    print(f"[{tag}] {' '.join(str(c) for c in cmd[:2])}: exit {r.returncode}, {time.time() - started:.1f} s")
    if r.returncode != 0:
        print(r.stdout[-4000:], r.stderr[-4000:])
    return r.returncode


def ocpp_day(root, k0, k1, out, extra):
    """tools/run_day.sh --chargers ocpp over [k0, k1] into out, udpm port 31116 and charger port
    31117 (the tests are serial), with BUDGET and the caller's extra arguments."""
    return [root / "tools" / "run_day.sh", "--chargers", "ocpp", "--config", root / "config" / "fleet.yaml",
            "--from", k0, "--to", k1, "--out", out, "--port", 31116, "--charger-port", 31117, "--keep-logs", "none",
            "--no-plots", "--no-baselines", "--round-timeout-ms", 60000] + BUDGET + extra
