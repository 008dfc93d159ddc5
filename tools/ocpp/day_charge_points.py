#!/usr/bin/env python3
"""A day of charge points for `tools/run_day.sh --chargers ocpp` (docs/ocpp.md "A day over OCPP").

One process runs one charge point per station (the charge_point_sim.py classes: PyPI ocpp 2.1.0,
every message checked against the official schemas both ways), each connected to its own
pev-charger (station i's at ws://127.0.0.(2 + i):PORT/CP<i>). The day runs in lockstep with the fleet on a compressed scenario clock: OCPP time
is the scenario's own UTC (slot k starts at --t0-utc + 900 k; timestamps, departures and meter
readings are in it), while wall time runs as fast as the horizons do. Before horizon k the
driver writes k to CONTROL/go; every charge point then
  1. meters slot k-1: it draws min(the limit of its TxProfile in force at slot k-1, the EV's AC
     limit, what the EV still takes), stores eta of it, and sends MeterValues stamped at slot k
     (the register, a lifetime reading from a per-charger offset, truncated to --meter-wh, whole
     Wh by default; 1.6 sends it in Wh, 2.0.1 in kWh);
  2. ends the transaction of an EV leaving at k (StopTransaction / TransactionEvent Ended);
  3. plugs in an EV arriving at k (on the first slot, every EV plugged in then), stamped at its
     arrival slot; a 2.0.1 one sends NotifyEVChargingNeeds, and every driver declares departure,
     energy and AC limit with pev-declare (1.6 has no message for them; 2.0.1's evMaxCurrent is
     whole amps); then it waits until its pev-charger has the transaction with those needs in its
     state file;
and the process writes k to CONTROL/done. Before metering slot k-1 a charge point waits for the
TxProfile of that slot when its station committed one (commit_<i>.json starts at slot k-1).
The mix: even stations speak 1.6, odd 2.0.1; stations 1 mod 4 accept amps only; stations 2 mod
5 take 24 periods at most; --ignore lists stations whose chargers accept profiles and draw the
EV's full power anyway.

    day_charge_points.py --config FLEET.yaml --from K0 --to K1 --port P --password-file F
        --state DIR --control DIR --declare PEV_DECLARE --log LOG.json [--ignore I,J]
        [--mix mixed|watts] [--meter-wh 1]

The fleet's stations, fleet.start, sessions_file and each station's p_max_kw and eta are read
from the config file itself (a --set of the day does not reach them).
"""
import argparse
import base64
import asyncio
import csv
import json
import math
import os
import pathlib
import subprocess
import sys
from datetime import datetime
from zoneinfo import ZoneInfo

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import charge_point_sim as sim  # noqa: E402
import websockets  # noqa: E402
import yaml  # noqa: E402
from ocpp.v201 import call as call201  # noqa: E402

SLOT_S, SLOT_H, VOLTS, PHASES = 900, 0.25, 230.0, 3


def station_kind(i, ignore, mix="mixed"):
    """The charge point of station i in the day's mix (--mix watts: none takes amps only)."""
    return {"id": f"CP{i}", "version": "1.6" if i % 2 == 0 else "2.0.1",
            "units": ["A"] if i % 4 == 1 and mix == "mixed" else ["W", "A"], "max_periods": 24 if i % 5 == 2 else 96,
            "max_stack_level": 3, "ignore_profiles": i in ignore}


def read_sessions(path, stations):
    out = {i: [] for i in range(stations)}
    with open(path) as f:
        for row in csv.DictReader(line for line in f if not line.startswith("#")):
            s = {k: float(row[k]) for k in ("energy_kwh", "max_power_kw")}
            s.update(arrival=int(row["arrival_slot"]), departure=int(row["departure_slot"]))
            if int(row["station"]) < stations:
                out[int(row["station"])].append(s)
    return out


def limit_kw(schedule, at_utc):
    """The limit in force at at_utc of an installed schedule, in kW (A per phase: times V, phases)."""
    start = datetime.fromisoformat(schedule["start_schedule"].replace("Z", "+00:00")).timestamp()
    period = schedule["charging_schedule_period"][0]
    for p in schedule["charging_schedule_period"]:
        if p["start_period"] <= at_utc - start:
            period = p
    limit = float(period["limit"])
    if schedule["charging_rate_unit"] == "W":
        return limit / 1000.0
    return limit * VOLTS * period.get("number_phases", PHASES) / 1000.0


class DayPoint:
    """One station's charge point and the EV plugged into it."""

    def __init__(self, args, i, sessions):
        self.args, self.i, self.sessions = args, i, sessions
        self.spec = station_kind(i, args.ignore, args.mix)
        self.rec = sim.Recorder(self.spec)
        self.ev = None
        self.register_wh = 1000.0 * (17 + i)  # a lifetime register, not session energy (pitfall 11)
        self.delivered = []  # per session: arrival, stored kWh, drawn per slot

    def utc(self, k):
        return self.args.t0_utc + SLOT_S * k

    async def connect(self):
        url = f"ws://127.0.0.{2 + self.i}:{self.args.port}/{self.spec['id']}"
        token = "Basic " + base64.b64encode(f"{self.spec['id']}:{self.args.password}".encode()).decode()
        proto = "ocpp1.6" if self.spec["version"] == "1.6" else "ocpp2.0.1"
        for attempt in range(600):  # its pev-charger may still be starting (a readiness wait)
            try:
                self.ws = await websockets.connect(url, subprotocols=[proto], extra_headers={"Authorization": token},
                                                   open_timeout=30)
                break
            except OSError:
                await asyncio.sleep(0.05)
        cls = sim.Cp16Sim if self.spec["version"] == "1.6" else sim.Cp201Sim
        self.cp = cls(self.spec["id"], self.ws, response_timeout=30)
        self.cp.rec = self.rec
        self.listener = asyncio.create_task(self.cp.start())
        self.runner = sim.Runner(self.cp, self.rec, self.args.t0_utc)
        await self.runner.boot(None)

    async def wait_profile_for(self, k):
        """The TxProfile of slot k, when this station committed one (a readiness wait)."""
        try:
            commit = json.loads((self.args.state / f"commit_{self.i}.json").read_text())
        except (OSError, ValueError):
            return
        if commit.get("start_utc") != self.utc(k):
            return
        want = sim.iso(self.utc(k))
        for _ in range(600):
            installed = getattr(self.cp, "installed", None)
            if installed and installed.get("start_schedule") == want:
                return
            await asyncio.sleep(0.05)
        self.rec.add(dir="timeout", what=f"no TxProfile for slot {k}")

    def draw_kw(self, k):
        installed = getattr(self.cp, "installed", None)
        limit = self.args.p_max[self.i] if self.spec["ignore_profiles"] or not installed else limit_kw(installed, self.utc(k))
        room = max(self.ev["energy_kwh"] - self.ev["stored_kwh"], 0.0)
        return max(0.0, min(limit, self.ev["max_power_kw"], self.args.p_max[self.i], room / (self.args.eta[self.i] * SLOT_H)))

    async def meter(self, k):
        """Slot k-1's energy, read at the start of slot k."""
        await self.wait_profile_for(k - 1)
        p = self.draw_kw(k - 1)
        self.ev["stored_kwh"] += self.args.eta[self.i] * p * SLOT_H
        self.ev["drawn_kw"][str(k - 1)] = p
        self.register_wh += p * SLOT_H * 1000.0
        await self.runner.meter({"t": SLOT_S * k, "register_wh": self.shown_wh(),
                                 "unit": "Wh" if self.spec["version"] == "1.6" else "kWh"})

    def shown_wh(self):
        """The register as the meter shows it: truncated to its resolution (whole Wh by default),
        sent in Wh (1.6) or kWh (2.0.1: both occur, pitfall 11)."""
        res = self.args.meter_wh
        return math.floor(self.register_wh / res + 1e-9) * res if res > 0 else self.register_wh

    async def plug(self, s, k):
        self.ev = dict(s, stored_kwh=0.0, drawn_kw={})
        self.delivered.append(self.ev)
        self.cp.installed = None
        self.register_wh = math.ceil(self.register_wh)  # 1.6's meterStart is whole Wh
        await self.runner.plug({"t": SLOT_S * s["arrival"], "meter_wh": self.register_wh,
                                "transaction_id": f"tx-{self.spec['id']}-{s['arrival']}"})
        departure, energy_wh = self.utc(s["departure"]), s["energy_kwh"] * 1000.0
        if self.spec["version"] == "2.0.1":
            amps = s["max_power_kw"] * 1000.0 / (VOLTS * PHASES)
            needs = {"requested_energy_transfer": "AC_three_phase", "departure_time": sim.iso(departure),
                     "ac_charging_parameters": {"energy_amount": int(round(energy_wh)), "ev_min_current": 6,
                                                "ev_max_current": max(int(amps), 1), "ev_max_voltage": 400}}
            await self.runner.call(call201.NotifyEVChargingNeeds(charging_needs=needs, evse_id=1))
        # The driver's app: departure and energy (1.6 has no message for them) and the EV's AC
        # limit, finer than 2.0.1's whole amps.
        subprocess.run([self.args.declare, "--state-dir", str(self.args.state), "--station", str(self.i),
                        "--departure", sim.iso(departure), "--energy-kwh", f"{s['energy_kwh']:.6f}",
                        "--max-power-kw", f"{s['max_power_kw']:.6f}"], check=True)
        await self.wait_needs(departure, s["max_power_kw"] * 1000.0)
        if s["arrival"] < k:  # plugged in before the day's first slot: its meter read there too
            await self.runner.meter({"t": SLOT_S * k, "register_wh": self.shown_wh(),
                                     "unit": "Wh" if self.spec["version"] == "1.6" else "kWh"})

    async def wait_needs(self, departure, max_w):
        path = self.args.state / f"charger_{self.i}.json"
        for _ in range(600):
            try:
                txs = json.loads(path.read_text())["transactions"].values()
                if any(t["ended_utc"] == 0 and t["departure_utc"] == departure and abs(t.get("ev_max_w", 0) - max_w) < 1e-3
                       for t in txs):
                    return
            except (OSError, ValueError, KeyError):
                pass
            await asyncio.sleep(0.05)
        self.rec.add(dir="timeout", what="the endpoint never recorded the declaration")

    async def step(self, k):
        if self.ev and k > self.args.from_slot:
            await self.meter(k)
        if self.ev and self.ev["departure"] <= k:
            await self.runner.stop({"t": SLOT_S * k, "meter_wh": self.shown_wh()})
            self.ev = None
        for s in self.sessions:
            starts = s["arrival"] == k or (k == self.args.from_slot and s["arrival"] < k < s["departure"])
            if starts and self.ev is None:
                await self.plug(s, k)


async def main_async(args):
    sessions = read_sessions(args.sessions, args.stations)
    points = [DayPoint(args, i, sessions[i]) for i in range(args.stations)]
    await asyncio.gather(*(p.connect() for p in points))
    go, done = args.control / "go", args.control / "done"
    k = args.from_slot
    while k <= args.to_slot + 1:  # the last metering is of slot to_slot, read at to_slot + 1
        try:
            asked = int(go.read_text())
        except (OSError, ValueError):
            asked = -1
        if asked < k:
            await asyncio.sleep(0.05)
            continue
        await asyncio.gather(*(p.step(k) for p in points))
        tmp = args.control / "done.tmp"
        tmp.write_text(str(k))
        os.replace(tmp, done)
        k += 1
    for p in points:
        p.listener.cancel()
        await p.ws.close()
    return [{"id": p.spec["id"], "version": p.spec["version"], "units": p.spec["units"],
             "sessions": p.delivered, "events": p.rec.events} for p in points]


def cycled(value, default, n):
    values = value if isinstance(value, list) else [default if value is None else value]
    return [float(values[i % len(values)]) for i in range(n)]


def fleet_of(config_path):
    """What the charge points need of the fleet config: its stations, slot 0 in UTC (fleet.start
    is Amsterdam local time), the sessions file, each station's rating and eta (a list cycles)."""
    with open(config_path) as f:
        c = yaml.safe_load(f)
    fleet, station = c.get("fleet", {}), c.get("station", {})
    start = datetime.fromisoformat(str(fleet.get("start", "2023-06-05T00:00")))
    t0 = int(start.replace(tzinfo=ZoneInfo("Europe/Amsterdam")).timestamp())
    n = int(fleet.get("stations", 40))
    sessions = pathlib.Path(config_path).resolve().parent / fleet["sessions_file"]
    return n, t0, sessions, cycled(station.get("p_max_kw"), 11.0, n), cycled(station.get("eta"), 0.95, n)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name, kind in (("config", str), ("from", int), ("to", int), ("port", int), ("password-file", str),
                       ("state", pathlib.Path), ("control", pathlib.Path), ("declare", str), ("log", str)):
        dest = {"from": "from_slot", "to": "to_slot"}.get(name, name.replace("-", "_"))
        parser.add_argument("--" + name, type=kind, required=True, dest=dest)
    parser.add_argument("--ignore", default="")
    parser.add_argument("--mix", choices=("mixed", "watts"), default="mixed")
    parser.add_argument("--meter-wh", type=float, default=1.0, dest="meter_wh",
                        help="the register's resolution in Wh (1: whole Wh; 0: exact)")
    args = parser.parse_args()
    args.ignore = {int(x) for x in args.ignore.split(",") if x}
    args.password = pathlib.Path(args.password_file).read_text().strip()
    args.stations, args.t0_utc, args.sessions, args.p_max, args.eta = fleet_of(args.config)
    results = asyncio.run(main_async(args))
    with open(args.log + ".tmp", "w") as f:
        json.dump({"t0_utc": args.t0_utc, "charge_points": results}, f, indent=1)
    os.replace(args.log + ".tmp", args.log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
