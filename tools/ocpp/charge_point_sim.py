#!/usr/bin/env python3
"""Independent OCPP charge points for pev-charger's tests (docs/ocpp.md "The charger simulator").

Built on PyPI's ocpp 2.1.0 (mobilityhouse), which checks every message it sends and every one it
receives against the official OCPP 1.6 / 2.0.1 JSON schemas, over PyPI's websockets. One process
runs the charge points of a spec file, each following its own steps, and writes what happened
(every CALL both ways, every answer, every refusal) to a JSON log the tests read.

    charge_point_sim.py --spec SPEC.json --log LOG.json

A spec: {"url": "ws://127.0.0.1:PORT", "ca": null or a CA PEM path, "t0_utc": epoch seconds,
"charge_points": [{"id", "password", "version": "1.6" | "2.0.1", "url" (overrides the spec's), "units": ["W", "A"],
"max_periods": 96, "max_stack_level": 3, "ignore_profiles": false, "voltage_v": 230,
"composite_unit": "W" | "A", "composite_omit_phases": false, "composite_scale": 1,
"ev_min_current_a": 0, "steps": [...]}]}.
An accepted TxProfile with a limit in (0, ev_min_current_a) per phase logs {"dir": "ev_stall"}
per such period (stalling_periods: an EV that would stop for good, pitfall 8).
A profile breaking a shape rule (shape_fault) is Rejected with why "shape:<rule>"; the
GetCompositeSchedule answer reports the installed TxProfile's period in force (composite_period).
Steps: "boot", {"plug": {"t": s, "meter_wh": Wh}}, {"wait_profile": seconds},
{"meter": {"t": s, "register_wh": Wh, "unit": "Wh"|"kWh"}}, {"needs": {"departure_t": s,
"energy_wh": Wh}}, {"stop": {"t": s, "meter_wh": Wh}}, {"raw": text, "expect_reply": bool},
"heartbeat", {"sleep": s}, {"resume": {"transaction_id": id}} (carry on an earlier run's).
A refused connection is logged as {"dir": "refused", "status": HTTP status, 0 for a TLS failure}.
"""
import argparse
import asyncio
import json
import ssl
import sys
import time
from datetime import datetime, timezone
from decimal import Decimal

import websockets
from ocpp.routing import on
from ocpp.v16 import ChargePoint as Cp16, call as call16, call_result as result16
from ocpp.v16.enums import Action as Action16
from ocpp.v201 import ChargePoint as Cp201, call as call201, call_result as result201
from ocpp.v201.enums import Action as Action201


def iso(epoch_s):
    return datetime.fromtimestamp(epoch_s, timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def plain(value):
    """Decimals (1.6 hands limits over as Decimal) as floats, for the JSON log."""
    if isinstance(value, Decimal):
        return float(value)
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


class Recorder:
    """What one charge point saw: the server's CALLs and our answers, our CALLs and theirs."""

    def __init__(self, spec):
        self.spec = spec
        self.events = []
        self.profile_event = asyncio.Event()
        self.raw_replies = asyncio.Queue()
        self.raw_ids = set()

    def add(self, **event):
        event["wall"] = time.time()  # for benchmarks (tools/bench/ocpp_commit_latency.py), never asserted
        self.events.append(plain(event))


def shape_fault(profile, schedule, periods):
    """The shape rules a schema cannot say (pitfall 5), as a strict charger checks them: an
    Absolute profile has a startSchedule, the first startPeriod is 0 and they ascend, a
    station-wide maximum is never Relative, phaseToUse only with numberPhases 1. "" if none."""
    kind, purpose = profile["charging_profile_kind"], profile["charging_profile_purpose"]
    if kind == "Absolute" and not schedule.get("start_schedule"):
        return "absolute_without_start"
    starts = [p["start_period"] for p in periods]
    if not starts or starts[0] != 0:
        return "first_start_period_not_0"
    if any(b <= a for a, b in zip(starts, starts[1:])):
        return "start_periods_not_ascending"
    if kind == "Relative" and purpose in ("ChargePointMaxProfile", "ChargingStationMaxProfile"):
        return "relative_max_profile"
    if any("phase_to_use" in p and p.get("number_phases", 3) != 1 for p in periods):
        return "phase_to_use_without_one_phase"
    return ""


def profile_verdict(spec, profile, schedule, unit, periods):
    """Accepted or Rejected as a strict charger decides (pitfalls 2, 3, 5, 10)."""
    fault = shape_fault(profile, schedule, periods)
    if fault:
        return "Rejected", "shape:" + fault
    if unit not in spec.get("units", ["W", "A"]):
        return "Rejected", "unit"
    if len(periods) > spec.get("max_periods", 96):
        return "Rejected", "periods"
    if profile["stack_level"] > spec.get("max_stack_level", 3):
        return "Rejected", "stack_level"
    return "Accepted", ""


def stalling_periods(spec, unit, periods):
    """Pitfall 8: the periods whose limit is above 0 but below the EV's minimum current
    (spec["ev_min_current_a"] per phase, IEC 61851's 6 A for most), which such an EV takes as a
    stop it does not resume from. A limit of 0 is a pause it resumes from. [] without a minimum."""
    least = spec.get("ev_min_current_a", 0)
    volts = spec.get("voltage_v", 230)
    amps = lambda p: float(p["limit"]) / (1 if unit == "A" else volts * p.get("number_phases", 3))
    return [plain(p) for p in periods if least > 0 and 0 < amps(p) < least - 1e-9]


def composite_period(spec, installed, asked_unit):
    """The installed TxProfile's period in force now, as this charger reports it (pitfall 3): in
    spec["composite_unit"] (default: the unit asked for), numberPhases left out when
    spec["composite_omit_phases"] (a reader must then assume 3), times spec["composite_scale"]
    (a charger that will draw something else), rounded down to 0.1. None with no TxProfile."""
    if not installed:
        return None, asked_unit
    start = datetime.fromisoformat(installed["start_schedule"].replace("Z", "+00:00")).timestamp()
    first = installed["charging_schedule_period"][0]
    for period in installed["charging_schedule_period"]:  # the one in force now (pitfall 6: a past start)
        if period["start_period"] <= time.time() - start:
            first = period
    volts, phases = spec.get("voltage_v", 230), first.get("number_phases", 3)
    watts = float(first["limit"]) * (1 if installed["charging_rate_unit"] == "W" else volts * phases)
    watts *= spec.get("composite_scale", 1)
    unit = spec.get("composite_unit", asked_unit)
    limit = watts if unit == "W" else watts / (volts * phases)
    period = {"start_period": 0, "limit": int(limit * 10 + 1e-9) / 10}
    if not spec.get("composite_omit_phases", False):
        period["number_phases"] = phases
    return period, unit


class Mixin:
    async def route_message(self, raw_msg):
        msg = json.loads(raw_msg)
        if isinstance(msg, list) and len(msg) > 1 and msg[1] in self.rec.raw_ids:
            self.rec.raw_ids.discard(msg[1])
            await self.rec.raw_replies.put(msg)
            return
        if isinstance(msg, list) and msg and msg[0] == 2:
            self.rec.add(dir="in", action=msg[2], payload=msg[3])
        await super().route_message(raw_msg)

    async def _send(self, message):
        msg = json.loads(message)
        if msg[0] == 4:
            self.rec.add(dir="error_out", code=msg[2], description=msg[3])
        await super()._send(message)

    def answer_profile(self, profile, schedule, transaction_id):
        unit, periods = schedule["charging_rate_unit"], schedule["charging_schedule_period"]
        status, why = profile_verdict(self.rec.spec, profile, schedule, unit, periods)
        purpose = profile["charging_profile_purpose"]
        self.rec.add(dir="profile", purpose=purpose, status=status, why=why, unit=unit,
                     periods=periods, transaction_id=transaction_id, profile=profile)
        if status == "Accepted" and purpose == "TxProfile":
            self.installed = schedule
            for period in stalling_periods(self.rec.spec, unit, periods):
                self.rec.add(dir="ev_stall", period=period)
            self.rec.profile_event.set()
        return status


class Cp16Sim(Mixin, Cp16):
    @on(Action16.set_charging_profile)
    def on_profile(self, connector_id, cs_charging_profiles, **_):
        status = self.answer_profile(cs_charging_profiles, cs_charging_profiles["charging_schedule"],
                                     cs_charging_profiles.get("transaction_id"))
        return result16.SetChargingProfile(status=status)

    @on(Action16.get_composite_schedule)
    def on_composite(self, connector_id, duration, charging_rate_unit="W", **_):
        period, unit = composite_period(self.rec.spec, getattr(self, "installed", None), charging_rate_unit)
        self.rec.add(dir="composite", connector=connector_id, duration=duration, unit=unit, period=period)
        if period is None:
            return result16.GetCompositeSchedule(status="Rejected")
        period["limit"] = round(period["limit"], 1)  # a float: the library cannot send a Decimal
        schedule = {"duration": duration, "start_schedule": iso(time.time()), "charging_rate_unit": unit,
                    "charging_schedule_period": [period]}
        return result16.GetCompositeSchedule(status="Accepted", connector_id=connector_id,
                                             schedule_start=iso(time.time()), charging_schedule=schedule)


    @on(Action16.change_configuration)
    def on_configuration(self, key, value, **_):
        self.rec.add(dir="configuration", key=key, value=value)
        return result16.ChangeConfiguration(status="Accepted" if key == "MeterValueSampleInterval" else "NotSupported")


class Cp201Sim(Mixin, Cp201):
    @on(Action201.set_variables)
    def on_variables(self, set_variable_data, **_):
        results = []
        for d in set_variable_data:
            known = d["component"]["name"] == "SampledDataCtrlr" and d["variable"]["name"] == "TxUpdatedInterval"
            self.rec.add(dir="configuration", key=d["variable"]["name"], value=d["attribute_value"])
            results.append({"attribute_status": "Accepted" if known else "UnknownVariable",
                            "component": d["component"], "variable": d["variable"]})
        return result201.SetVariables(set_variable_result=results)


    @on(Action201.set_charging_profile)
    def on_profile(self, evse_id, charging_profile, **_):
        status = self.answer_profile(charging_profile, charging_profile["charging_schedule"][0],
                                     charging_profile.get("transaction_id"))
        return result201.SetChargingProfile(status=status)

    @on(Action201.get_composite_schedule)
    def on_composite(self, duration, evse_id, charging_rate_unit="W", **_):
        period, unit = composite_period(self.rec.spec, getattr(self, "installed", None), charging_rate_unit)
        self.rec.add(dir="composite", connector=evse_id, duration=duration, unit=unit, period=period)
        if period is None:
            return result201.GetCompositeSchedule(status="Rejected")
        schedule = {"evse_id": evse_id, "duration": duration, "schedule_start": iso(time.time()),
                    "charging_rate_unit": unit, "charging_schedule_period": [period]}
        return result201.GetCompositeSchedule(status="Accepted", schedule=schedule)


class Runner:
    """Follows one charge point's steps on its connection."""

    def __init__(self, cp, rec, t0):
        self.cp, self.rec, self.t0 = cp, rec, t0
        self.v16 = rec.spec["version"] == "1.6"
        self.transaction_id = None
        self.seq = 0

    async def call(self, payload):
        response = await self.cp.call(payload, suppress=False)
        self.rec.add(dir="out", action=type(payload).__name__, response=plain(vars(response)))
        return response

    def meter_value(self, t, wh, unit="Wh", context=None):
        value = wh / 1000.0 if unit == "kWh" else wh
        sample = {"measurand": "Energy.Active.Import.Register"}
        if self.v16:
            sample.update(value=f"{value:.3f}".rstrip("0").rstrip("."), unit=unit)
        else:
            sample.update(value=value, unit_of_measure={"unit": unit})
        if context:
            sample["context"] = context
        return [{"timestamp": iso(self.t0 + t), "sampled_value": [sample]}]

    async def boot(self, _):
        if self.v16:
            await self.call(call16.BootNotification(charge_point_model="sim", charge_point_vendor="pevsched-test"))
        else:
            await self.call(call201.BootNotification(charging_station={"model": "sim", "vendor_name": "pevsched-test"},
                                                     reason="PowerUp"))

    async def heartbeat(self, _):
        await self.call(call16.Heartbeat() if self.v16 else call201.Heartbeat())

    async def plug(self, a):
        t, wh = a.get("t", 0), a.get("meter_wh", 0)
        if self.v16:
            await self.call(call16.StatusNotification(connector_id=1, error_code="NoError", status="Preparing"))
            r = await self.call(call16.StartTransaction(connector_id=1, id_tag="FREEVEND", meter_start=int(wh),
                                                        timestamp=iso(self.t0 + t)))
            self.transaction_id = r.transaction_id
        else:
            await self.call(call201.StatusNotification(timestamp=iso(self.t0 + t), connector_status="Occupied",
                                                       evse_id=1, connector_id=1))
            self.transaction_id = a.get("transaction_id", f"tx-{self.rec.spec['id']}-{t}")
            await self.event("Started", "CablePluggedIn", t, self.meter_value(t, wh, context="Transaction.Begin"),
                             evse={"id": 1, "connector_id": 1})

    async def event(self, kind, trigger, t, meter, **extra):
        self.seq += 1
        info = {"transaction_id": self.transaction_id}
        if kind == "Ended":
            info["stopped_reason"] = "EVDisconnected"
        await self.call(call201.TransactionEvent(event_type=kind, timestamp=iso(self.t0 + t), trigger_reason=trigger,
                                                 seq_no=self.seq, transaction_info=info, meter_value=meter, **extra))

    async def meter(self, a):
        mv = self.meter_value(a["t"], a["register_wh"], a.get("unit", "Wh"))
        if self.v16:
            await self.call(call16.MeterValues(connector_id=1, transaction_id=self.transaction_id, meter_value=mv))
        elif a.get("in_event", False):
            await self.event("Updated", "MeterValuePeriodic", a["t"], mv)
        else:
            await self.call(call201.MeterValues(evse_id=1, meter_value=mv))

    async def needs(self, a):
        needs = {"requested_energy_transfer": "AC_three_phase",
                 "departure_time": iso(self.t0 + a["departure_t"]),
                 "ac_charging_parameters": {"energy_amount": int(a["energy_wh"]), "ev_min_current": 6,
                                            "ev_max_current": 16, "ev_max_voltage": 400}}
        await self.call(call201.NotifyEVChargingNeeds(charging_needs=needs, evse_id=1))

    async def stop(self, a):
        t, wh = a["t"], a["meter_wh"]
        if self.v16:
            await self.call(call16.StopTransaction(meter_stop=int(wh), timestamp=iso(self.t0 + t),
                                                   transaction_id=self.transaction_id, reason="EVDisconnected"))
            await self.call(call16.StatusNotification(connector_id=1, error_code="NoError", status="Available"))
        else:
            await self.event("Ended", "EVDeparted", t, self.meter_value(t, wh, context="Transaction.End"))

    async def wait_profile(self, seconds):
        try:
            await asyncio.wait_for(self.rec.profile_event.wait(), seconds)
            self.rec.profile_event.clear()
        except asyncio.TimeoutError:
            self.rec.add(dir="timeout", what="no accepted TxProfile")

    async def raw(self, text):
        """A frame the library would never send; its answer, if any, is logged."""
        try:
            frame_id = json.loads(text)[1]
        except (ValueError, IndexError, KeyError, TypeError):
            frame_id = "-1"
        self.rec.raw_ids.add(frame_id if isinstance(frame_id, str) else "-1")
        self.rec.raw_ids.add("-1")
        await self.cp._connection.send(text)
        try:
            reply = await asyncio.wait_for(self.rec.raw_replies.get(), 2.0)
        except asyncio.TimeoutError:
            reply = None
        self.rec.add(dir="raw", sent=text, reply=reply)

    async def resume(self, a):
        """Carry on a transaction started by an earlier run (after the endpoint restarted)."""
        self.transaction_id = a["transaction_id"]

    async def sleep(self, seconds):
        await asyncio.sleep(seconds)

    async def run(self, steps):
        for step in steps:
            name, arg = (step, None) if isinstance(step, str) else next(iter(step.items()))
            await getattr(self, name)(arg)


async def run_charge_point(spec, url, ca, t0):
    rec = Recorder(spec)
    context = None
    if url.startswith("wss://"):
        context = ssl.create_default_context(cafile=ca)
    subprotocol = "ocpp1.6" if spec["version"] == "1.6" else "ocpp2.0.1"
    headers = {}
    if spec.get("password") is not None:
        import base64
        token = base64.b64encode(f"{spec.get('auth_id', spec['id'])}:{spec['password']}".encode()).decode()
        headers["Authorization"] = "Basic " + token
    path = spec.get("path", spec["id"])
    try:
        async with websockets.connect(f"{url}/{path}", subprotocols=[subprotocol], ssl=context,
                                      extra_headers=headers, open_timeout=10) as ws:
            rec.add(dir="connected", subprotocol=ws.subprotocol)
            cls = Cp16Sim if spec["version"] == "1.6" else Cp201Sim
            cp = cls(spec["id"], ws, response_timeout=10)
            cp.rec = rec
            listener = asyncio.create_task(cp.start())
            try:
                await Runner(cp, rec, t0).run(spec.get("steps", []))
            except Exception as e:  # noqa: BLE001 - every failure goes into the log for the test
                rec.add(dir="failure", error=f"{type(e).__name__}: {e}")
            listener.cancel()
    except websockets.exceptions.InvalidStatusCode as e:  # websockets 13's (legacy) client
        rec.add(dir="refused", status=e.status_code)
    except (OSError, websockets.exceptions.WebSocketException, ssl.SSLError) as e:
        rec.add(dir="refused", status=0, error=f"{type(e).__name__}: {e}")
    return {"id": spec["id"], "version": spec["version"], "events": rec.events}


async def main_async(spec):
    t0 = spec.get("t0_utc", 1798848000)
    jobs = [run_charge_point(cp, cp.get("url", spec.get("url")), spec.get("ca"), t0) for cp in spec["charge_points"]]
    return await asyncio.gather(*jobs)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", required=True)
    parser.add_argument("--log", required=True)
    args = parser.parse_args()
    with open(args.spec) as f:
        spec = json.load(f)
    results = asyncio.run(main_async(spec))
    with open(args.log + ".tmp", "w") as f:
        json.dump({"charge_points": results}, f, indent=1)
    import os
    os.replace(args.log + ".tmp", args.log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
