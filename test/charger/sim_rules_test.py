#!/usr/bin/env python3
"""The charge point simulator's own rules (tools/ocpp/charge_point_sim.py), checked apart from
pev-charger so that a profile it accepts is known to have passed a check that can fail: each
shape rule of pitfall 5 refuses its own break, and the composite answer of pitfall 3 converts
units and phases as hand arithmetic at 230 V says, and pitfall 8's stalls are the limits in (0, min).
Usage: sim_rules_test.py REPO_ROOT (run with the venv's python; exit 0 on success)."""
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(sys.argv[1]) / "tools" / "ocpp"))
import charge_point_sim as sim  # noqa: E402

failures = []


def check(name, got, want):
    if got != want:
        failures.append(f"{name}: got {got!r}, want {want!r}")


def profile(kind="Absolute", purpose="TxProfile"):
    return {"charging_profile_kind": kind, "charging_profile_purpose": purpose}


good = [{"start_period": 0, "limit": 16}, {"start_period": 900, "limit": 8}]
start = {"start_schedule": "2027-01-01T00:00:00Z"}
check("good", sim.shape_fault(profile(), start, good), "")
check("relative guard", sim.shape_fault(profile("Relative", "TxDefaultProfile"), {}, good[:1]), "")
check("no start", sim.shape_fault(profile(), {}, good), "absolute_without_start")
check("first not 0", sim.shape_fault(profile(), start, [{"start_period": 1, "limit": 1}]), "first_start_period_not_0")
check("not ascending", sim.shape_fault(profile(), start, [good[0], {"start_period": 0, "limit": 1}]),
      "start_periods_not_ascending")
check("relative max", sim.shape_fault(profile("Relative", "ChargePointMaxProfile"), {}, good), "relative_max_profile")
check("phase_to_use", sim.shape_fault(profile(), start, [{"start_period": 0, "limit": 1, "phase_to_use": 2}]),
      "phase_to_use_without_one_phase")
check("verdict", sim.profile_verdict({}, dict(profile(), stack_level=0), {}, "W", good)[1], "shape:absolute_without_start")

past = "2020-01-01T00:00:00Z"  # long started: the last period is in force
future = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(time.time() + 3600))  # not yet: the first
amps = {"start_schedule": future, "charging_rate_unit": "A",
        "charging_schedule_period": [{"start_period": 0, "limit": 10.1, "number_phases": 1},
                                     {"start_period": 900, "limit": 6}]}
check("A asked", sim.composite_period({}, amps, "A"), ({"start_period": 0, "limit": 10.1, "number_phases": 1}, "A"))
check("W answered", sim.composite_period({"composite_unit": "W"}, amps, "A")[0]["limit"], 2323.0)  # 10.1 A * 230 V
check("phases left out", "number_phases" in sim.composite_period({"composite_omit_phases": True}, amps, "A")[0], False)
check("in force", sim.composite_period({"composite_unit": "W"}, dict(amps, start_schedule=past), "A")[0]["limit"],
      4140.0)  # 6 A * 230 V * 3 phases (left out: 3)
check("scaled", sim.composite_period({"composite_scale": 2}, amps, "A")[0]["limit"], 20.2)
check("none", sim.composite_period({}, None, "W"), (None, "W"))

# Pitfall 8: 6 A per phase is 4140 W on three phases, 1380 W on one; 0 is a pause, not a stall.
w = [{"start_period": 0, "limit": 4139.9}, {"start_period": 900, "limit": 4140.0}, {"start_period": 1800, "limit": 0}]
check("stall W", [p["limit"] for p in sim.stalling_periods({"ev_min_current_a": 6}, "W", w)], [4139.9])
one = [{"start_period": 0, "limit": 1380.0, "number_phases": 1}, {"start_period": 900, "limit": 1379.9, "number_phases": 1}]
check("stall W 1 phase", [p["limit"] for p in sim.stalling_periods({"ev_min_current_a": 6}, "W", one)], [1379.9])
a = [{"start_period": 0, "limit": 5.9}, {"start_period": 900, "limit": 6.0}, {"start_period": 1800, "limit": 0.0}]
check("stall A", [p["limit"] for p in sim.stalling_periods({"ev_min_current_a": 6}, "A", a)], [5.9])
check("no minimum", sim.stalling_periods({}, "A", a), [])

for f in failures:
    print(f)
sys.exit(1 if failures else 0)
