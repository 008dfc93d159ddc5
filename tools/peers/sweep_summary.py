#!/usr/bin/env python3
"""tools/bench/seed_sweep.sh's report: from OUT/seed_<s>/report/summary.json for s = 1..N, one
row per day (OUT/sweep.csv) and the distribution over the days (OUT/summary.json, printed):
min, median and max of the departed sessions fully served (share), the energy to departed
sessions (kWh) and the energy cost (EUR) of the fleet, the centralised MPC, EDF and LLF; and the
days on which the fleet fully served at least EDF's share (and the MPC's), and each day's
fleet cost over the MPC's (fleet_cost_vs_mpc).
  sweep_summary.py OUT N
"""
import csv
import json
import pathlib
import statistics
import sys

SCHEDULES = {  # column prefix: where pev-day's summary.json keeps its KPIs
    "fleet": lambda s: s,
    "mpc": lambda s: s["baselines"]["centralised_mpc"],
    "edf": lambda s: s["peers"]["acn_edf"],
    "llf": lambda s: s["peers"]["acn_llf"],
}
KPIS = {"fully_served": "sessions_fully_served_share", "to_departed_kwh": "energy_delivered_kwh",
        "cost_eur": "energy_cost_eur"}


def day_row(seed, summary):
    row = {"seed": seed, "sessions_departed": summary["sessions_departed"]}
    for name, kpis in SCHEDULES.items():
        for col, key in KPIS.items():
            row[f"{name}_{col}"] = kpis(summary)[key]
    # The targets compare the fleet's cost with the MPC's of the same day (docs/day.md "Peers").
    row["fleet_cost_vs_mpc"] = row["fleet_cost_eur"] / row["mpc_cost_eur"] if row["mpc_cost_eur"] else float("nan")
    return row


def main():
    if len(sys.argv) == 2 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0
    if len(sys.argv) != 3 or not sys.argv[2].isdigit():
        print(__doc__, file=sys.stderr)
        return 2
    out, days = pathlib.Path(sys.argv[1]), int(sys.argv[2])
    rows = [day_row(s, json.loads((out / f"seed_{s}" / "report" / "summary.json").read_text()))
            for s in range(1, days + 1)]
    with open(out / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    dist = {c: {"min": min(r[c] for r in rows), "median": statistics.median(r[c] for r in rows),
                "max": max(r[c] for r in rows)} for c in rows[0] if c != "seed"}
    # Fully-served shares are counts over the same departed sessions: compare the counts.
    ge = sum(round(r["fleet_fully_served"] * r["sessions_departed"]) >= round(r["edf_fully_served"] * r["sessions_departed"])
             for r in rows)
    ge_mpc = sum(round(r["fleet_fully_served"] * r["sessions_departed"]) >= round(r["mpc_fully_served"] * r["sessions_departed"])
                 for r in rows)
    summary = {"days": days, "seeds": [r["seed"] for r in rows], "distribution": dist,
               "days_fleet_fully_served_ge_edf": ge, "days_fleet_fully_served_ge_mpc": ge_mpc}
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(f"{'seed':>6} " + " ".join(f"{c:>17}" for c in dist))
    for r in rows:
        print(f"{r['seed']:>6} " + " ".join(f"{r[c]:17.3f}" for c in dist))
    for q in ("min", "median", "max"):
        print(f"{q:>6} " + " ".join(f"{dist[c][q]:17.3f}" for c in dist))
    print(f"days on which the fleet fully served >= EDF: {ge} of {days}, >= the MPC: {ge_mpc} of {days}; "
          f"{out}/sweep.csv, {out}/summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
