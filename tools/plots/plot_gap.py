#!/usr/bin/python3
"""pev-gap's plots from DIR/gap.csv and DIR/states.csv: the residual F - F* on a log axis, the
chosen station's x against iteration (all slots summed, or one slot) and the balance error, one
line per horizon. Run with /usr/bin/python3 (Debian's python3-matplotlib)."""
import argparse
import csv
import math
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def num(s):
    return float(s) if s not in ("", None) else math.nan


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=110)
    os.replace(path + ".tmp.png", path)  # never a half-written PNG
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--slot", type=int, default=-1, help="-1: sum over slots")
    args = ap.parse_args()
    gap = read(os.path.join(args.dir, "gap.csv"))
    by_h = defaultdict(list)
    for r in gap:
        by_h[r["horizon"]].append(r)

    fig, ax = plt.subplots(figsize=(7, 4))
    for h, rows in by_h.items():
        pts = [(int(r["iteration"]), abs(num(r["residual"]))) for r in rows]
        pts = [(k, v) for k, v in pts if v > 0 and math.isfinite(v)]  # log axis: no 0 or null
        if pts:
            ax.semilogy(*zip(*pts), label=f"horizon {h}")
    ax.set_xlabel("iteration")
    ax.set_ylabel("|F(x_k) - F*|")
    ax.set_title("residual")
    if by_h:
        ax.legend()
    save(fig, os.path.join(args.dir, "gap_residual.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    for h, rows in by_h.items():
        pts = [(int(r["iteration"]), num(r["balance_error"])) for r in rows]
        if pts:
            ax.plot(*zip(*pts), label=f"horizon {h}")
    ax.set_xlabel("iteration")
    ax.set_ylabel("max_t |sum a_i x_i - P| / max(|P|,1)")
    ax.set_title("balance error")
    save(fig, os.path.join(args.dir, "gap_balance.png"))

    states = defaultdict(lambda: defaultdict(float))
    station = "?"
    for r in read(os.path.join(args.dir, "states.csv")):
        station = r["station"]
        if args.slot < 0 or int(r["slot"]) == args.slot:
            states[r["horizon"]][int(r["iteration"])] += num(r["x"])
    fig, ax = plt.subplots(figsize=(7, 4))
    for h, xs in states.items():
        ks = sorted(xs)
        ax.plot(ks, [xs[k] for k in ks], label=f"horizon {h}")
    what = "sum over slots" if args.slot < 0 else f"slot {args.slot}"
    ax.set_xlabel("iteration")
    ax.set_ylabel("x (kW)")
    ax.set_title(f"station {station}, {what}")
    save(fig, os.path.join(args.dir, "gap_states.png"))


if __name__ == "__main__":
    main()
