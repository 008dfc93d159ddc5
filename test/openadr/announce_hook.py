#!/usr/bin/env python3
"""run_day.sh's --horizon-hook for the fleet day under a cut announced mid-day (vtn_fleet_day.py):
before horizon $PEV_ANNOUNCE_AT the operator creates the cut event through the VTN's API, as it
would while the day runs, then waits until pev-signals (polling beside the fleet) has it in the
signal file, so that horizon is the first to see it. Prints nothing (no extra arguments).
Usage: announce_hook.py K OUT (run_day.sh's hook arguments); the event, the VTN and the signal
file come from the environment (PEV_ANNOUNCE_*)."""
import json
import os
import pathlib
import sys
import time
import urllib.request

k, out = int(sys.argv[1]), pathlib.Path(sys.argv[2])
env = os.environ
if k != int(env["PEV_ANNOUNCE_AT"]):
    sys.exit(0)
req = urllib.request.Request(env["PEV_ANNOUNCE_VTN"] + "/events", data=env["PEV_ANNOUNCE_EVENT"].encode(),
                             method="POST", headers={"Content-Type": "application/json",
                                                     "Authorization": f"Bearer {env['PEV_ANNOUNCE_TOKEN']}"})
with urllib.request.urlopen(req, timeout=10) as r:
    event_id = json.loads(r.read())["id"]
(out / "announced").write_text(json.dumps({"event_id": event_id, "before_horizon": k, "unix_s": time.time()}))
signal = pathlib.Path(env["PEV_ANNOUNCE_SIGNAL_FILE"])
for _ in range(600):  # pev-signals polls every 0.2 s; a backstop, not a timed assertion
    try:
        if any(e.get("id") == event_id for e in json.loads(signal.read_text())["events"]):
            sys.exit(0)
    except (OSError, ValueError, KeyError):
        pass  # not written yet: pev-signals replaces it by rename, so a read sees a whole file or none
    time.sleep(0.1)
sys.exit(f"announce_hook: pev-signals did not fetch event {event_id} within 60 s")
