#!/usr/bin/env python3
"""The schedules of one pev-day summary.json side by side (tools/bench/peers.sh, docs/day.md "Peers"):
departed sessions fully served, energy to departed sessions, energy cost and the grid's
overload (or tracking error), one row per schedule; with --chart PNG, fully served (%)
against cost, one labelled point per schedule.
  peer_table.py SUMMARY_JSON [--chart PNG]
"""
import argparse
import json
import sys

GRID_KEYS = ("capacity_violation_kw_slots", "tracking_error_kw_slots")
NAMES = {"acn_edf": "EDF (acnportal)", "acn_llf": "LLF (acnportal)", "acn_uncontrolled": "uncontrolled (acnportal)"}


def schedules(summary):
    """(label, KPI dict) per schedule in the summary, in the table's order."""
    out = [("fleet", summary), ("centralised MPC", summary.get("baselines", {}).get("centralised_mpc")),
           ("offline", summary.get("offline")), ("uncontrolled", summary.get("baselines", {}).get("uncontrolled"))]
    out += [(NAMES.get(name, name), kpis) for name, kpis in summary.get("peers", {}).items()]
    return [(label, kpis) for label, kpis in out if kpis is not None]


def grid_key(summary):
    return next(k for k in GRID_KEYS if k in summary)


def table(summary):
    key = grid_key(summary)
    lines = [f"{'schedule':<26} {'fully served':>18} {'to departed kWh':>16} {'cost EUR':>9} {key:>28}"]
    for label, k in schedules(summary):
        n = k["sessions_departed"]
        share = k["sessions_fully_served_share"]
        served = f"{round(share * n)}/{n} ({100 * share:.1f} %)"
        lines.append(f"{label:<26} {served:>18} {k['energy_delivered_kwh']:16.1f} {k['energy_cost_eur']:9.2f} {k[key]:28.2f}")
    return "\n".join(lines)


def chart(summary, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    points = {}  # schedules that coincide (acnsim's uncontrolled and pev-day's) share one label
    for label, k in schedules(summary):
        xy = (round(k["energy_cost_eur"], 6), round(100 * k["sessions_fully_served_share"], 6))
        points.setdefault(xy, []).append(label)
    right = max(x for x, _ in points)
    span_x = max(right - min(x for x, _ in points), 1e-9)
    span_y = max(max(y for _, y in points) - min(y for _, y in points), 1e-9)
    placed = []  # points already labelled above themselves
    fig, ax = plt.subplots(figsize=(7, 5))
    for (x, y), labels in points.items():
        ax.scatter([x], [y])
        at_right = x == right  # the costliest point's label runs leftwards, inside the axes
        # A point close to one already labelled (the fleet and its MPC often are) takes its label
        # below, so the two do not print over each other.
        crowded = any(abs(x - px) < 0.08 * span_x and abs(y - py) < 0.05 * span_y for px, py in placed)
        if not crowded:
            placed.append((x, y))
        ax.annotate(" = ".join(labels), (x, y), textcoords="offset points",
                    xytext=(-5 if at_right else 5, -12 if crowded else 5),
                    fontsize=9, ha="right" if at_right else "left")
    ax.set_xlabel("energy cost (EUR)")
    ax.set_ylabel("departed sessions fully served (%)")
    ax.set_title(f"slots {summary['from_slot']}..{summary['to_slot']}, {summary['stations']} stations")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("summary")
    ap.add_argument("--chart", help="draw fully served against cost into this PNG")
    a = ap.parse_args()
    try:
        with open(a.summary) as f:
            summary = json.load(f)
        print(table(summary))
        if a.chart:
            chart(summary, a.chart)
    except (OSError, ValueError, KeyError, StopIteration) as e:
        print(f"peer_table: {a.summary}: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
