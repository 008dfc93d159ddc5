#!/usr/bin/python3
"""pev-day's plots from DIR/day.csv and DIR/sessions.csv: day_power.png (station power stacked,
fleet total, available P(t) and the baselines' totals, over the prices per tariff), day_price.png
(the prices alone) and day_energy.png (delivered against requested energy per session).
Usage: /usr/bin/python3 tools/plots/plot_day.py DIR (Debian's python3-matplotlib); exits 2 if a
CSV is missing or malformed."""
import csv
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import plot_common  # noqa: E402

# (column prefix, label, colour, marker) of the baselines; their columns may be empty throughout.
BASELINES = [("uncontrolled", "uncontrolled", "tab:red", "x"),
             ("centralised_mpc", "centralised MPC", "tab:green", "+"),
             ("offline", "offline", "tab:purple", "^")]


def read(path, required):
    """(header, rows as dicts); ValueError on missing columns or rows of the wrong length."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        head = reader.fieldnames or []
        if [c for c in required if c not in head]:
            raise ValueError(f"missing column(s) {', '.join(c for c in required if c not in head)}")
        rows = list(reader)
    for i, r in enumerate(rows):
        if None in r or None in r.values():
            raise ValueError(f"line {i + 2} does not have the header's {len(head)} fields")
    return head, rows


def col(rows, name, optional=False):
    """A column as floats; None for an optional one empty (or absent) in every row."""
    vals = [r.get(name, "") for r in rows]
    if optional and all(v == "" for v in vals):
        return None
    out = []
    for i, v in enumerate(vals):
        try:
            out.append(float(v))
        except ValueError:
            raise ValueError(f"line {i + 2}: {name} is {v!r}, not a number") from None
    return out


def load(out_dir):
    path = os.path.join(out_dir, "day.csv")
    try:
        head, rows = read(path, ["slot", "local_time", "available_kw", "fleet_kw"])
        stations = sorted((int(m[1]), m[0]) for m in (re.fullmatch(r"station_(\d+)_kw", c)
                                                      for c in head) if m)
        tariffs = [c for c in head if re.fullmatch(r"price_.+_per_kwh", c)]
        for bad, what in ((not rows, "data rows"), (not stations, "station_<i>_kw column"),
                          (not tariffs, "price_<tariff>_per_kwh column")):
            if bad:
                raise ValueError(f"no {what}")
        day = {c: col(rows, c) for c in ["slot", "available_kw", "fleet_kw"] + tariffs}
        day.update({b: col(rows, b + "_kw", optional=True) for b, *_ in BASELINES})
        day.update(stations=[col(rows, c) for _, c in stations], tariffs=tariffs,
                   time=[r["local_time"] for r in rows])
        path = os.path.join(out_dir, "sessions.csv")
        _, rows = read(path, ["departed", "requested_kwh", "delivered_kwh"])
        for i, r in enumerate(rows):
            if r["departed"] not in ("0", "1"):
                raise ValueError(f"line {i + 2}: departed is {r['departed']!r}, not 0 or 1")
        ses = {c: col(rows, c) for c in ("requested_kwh", "delivered_kwh")}
        ses.update({b: col(rows, b + "_delivered_kwh", optional=True) for b, *_ in BASELINES})
        ses["departed"] = [r["departed"] == "1" for r in rows]
    except (OSError, csv.Error, ValueError) as e:
        raise ValueError(f"{path}: {getattr(e, 'strerror', None) or e}") from None
    return day, ses


def steps(day, ys):
    """x and y of a where="post" step line over the day's slots, the last slot closed."""
    return plot_common.steps(day["slot"], ys)


def currency(tariff):
    """The unit a tariff's prices are in (src/charging/scenario/tariff.hpp): the NL day-ahead CSV is
    in EUR (its price_eur_per_mwh column), the TOU tariffs are US utilities' schedules, in $."""
    return "EUR" if tariff == "nl_day_ahead" else "$"


def price_panel(ax, day):
    """One price axis per currency (EUR left, $ on a twin axis at the right), each labelled with
    its unit: prices of different currencies are never read off one scale."""
    names = [c[len("price_"):-len("_per_kwh")] for c in day["tariffs"]]
    units = sorted({currency(n) for n in names}, key=lambda u: u != "EUR")
    axes = {u: ax if j == 0 else ax.twinx() for j, u in enumerate(units)}
    colours = iter(plt.rcParams["axes.prop_cycle"].by_key()["color"] * 4)
    for c, name in zip(day["tariffs"], names):
        axes[currency(name)].step(*steps(day, day[c]), where="post", color=next(colours),
                                  label=f"{name} ({currency(name)}/kWh)")
    for u, a in axes.items():
        a.set_ylabel(f"price ({u}/kWh)")
    handles = [h for a in axes.values() for h in a.get_legend_handles_labels()[0]]
    # On the axis drawn last (the twin's, if any), so no price line crosses the legend.
    list(axes.values())[-1].legend(handles, [h.get_label() for h in handles], loc="best", fontsize="small")
    ax.grid(alpha=0.3)
    # ~8 ticks on full hours, the date under the first one and wherever it changes.
    hours = [i for i, t in enumerate(day["time"]) if t.endswith(":00")] or range(len(day["time"]))
    ticks, labels, last = hours[::max(1, math.ceil(len(hours) / 8))], [], None
    for i in ticks:
        date, _, hm = day["time"][i].replace("T", " ").partition(" ")
        labels.append(hm if date == last else f"{hm}\n{date}")
        last = date
    ax.set_xticks([day["slot"][i] for i in ticks])
    ax.set_xticklabels(labels)
    ax.set_xlabel("local time")


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=110)
    os.replace(path + ".tmp.png", path)  # never a half-written PNG
    plt.close(fig)


def plot_power(out_dir, day):
    fig, (ax, axp) = plt.subplots(2, 1, figsize=(11, 7), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1]})
    n = len(day["stations"])
    few = n <= 10  # a legend entry and a Set3 colour per station; else one entry, viridis
    cmap = plt.get_cmap("Set3" if few else "viridis")
    labels = [f"station {i}" for i in range(n)] if few else ["stations (stacked)"]
    ax.stackplot(steps(day, day["fleet_kw"])[0], *[steps(day, s)[1] for s in day["stations"]],
                 colors=[cmap(i if few else i / (n - 1)) for i in range(n)], step="post", lw=0,
                 labels=labels + ["_nolegend_"] * (n - len(labels)), alpha=0.9 if few else 0.45)
    ax.step(*steps(day, day["fleet_kw"]), where="post", color="midnightblue", lw=2.5, label="fleet")
    ax.step(*steps(day, day["available_kw"]), where="post", color="k", ls="--", lw=1.5,
            label="P(t) available")
    for b, name, c, _ in BASELINES:
        if day[b] is not None:
            ax.step(*steps(day, day[b]), where="post", color=c, lw=1, label=name)
    ax.set_ylabel("power (kW)")
    if not any(v > 1e-3 for v in day["fleet_kw"]):
        plot_common.say_empty(ax, f"no EV charged on this day ({n} stations, fleet at 0 kW throughout)")
    ax.set_title(f"Committed charging over the day, {n} stations")
    ax.legend(loc="best", fontsize="small", ncol=2 if few else 1)
    ax.grid(alpha=0.3)
    price_panel(axp, day)
    save(fig, os.path.join(out_dir, "day_power.png"))
    fig, axp = plt.subplots(figsize=(11, 5))
    price_panel(axp, day)
    axp.set_title("Prices per tariff")
    save(fig, os.path.join(out_dir, "day_price.png"))


def plot_energy(out_dir, ses):
    fig, ax = plt.subplots(figsize=(7, 7))
    req, dep, got = ses["requested_kwh"], ses["departed"], ses["delivered_kwh"]
    for d, face, what in ((True, "tab:blue", "departed"), (False, "none", "still plugged in")):
        pts = [(r, g) for r, g, dd in zip(req, got, dep) if dd == d]
        if pts:
            ax.scatter(*zip(*pts), s=36, facecolors=face, edgecolors="tab:blue",
                       label=f"fleet, {what}")
    want, shares = sum(r for r, d in zip(req, dep) if d), []
    for b, name, c, m in [("delivered_kwh", "fleet", None, None)] + BASELINES:
        if ses[b] is not None:
            have = sum(g for g, d in zip(ses[b], dep) if d)
            shares.append(f"{name} {100 * have / want:.1f} %" if want > 0 else f"{name} n/a")
        if ses[b] is not None and m:
            ax.scatter(req, ses[b], s=14, color=c, marker=m, label=f"{name} (baseline)")
    if not req:
        plot_common.say_empty(ax, "no charging session on this day")
    top = max([1.0] + req + got)
    ax.plot([0, top], [0, top], color="grey", lw=1, label="delivered = requested")
    ax.set_xlabel("requested (kWh)")
    ax.set_ylabel("delivered (kWh)")
    ax.set_title(f"Energy per session ({len(req)} sessions, {sum(dep)} departed)\n"
                 f"delivered / requested over departed sessions:\n{', '.join(shares)}", fontsize=10)
    ax.legend(loc="upper left", fontsize="small")
    ax.grid(alpha=0.3)
    save(fig, os.path.join(out_dir, "day_energy.png"))


def main():
    if len(sys.argv) == 2 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0
    if len(sys.argv) != 2 or sys.argv[1].startswith("-"):
        print(__doc__, file=sys.stderr)
        return 2
    try:
        day, ses = load(sys.argv[1])
    except ValueError as e:
        print(f"plot_day: {e}", file=sys.stderr)
        return 2
    plot_power(sys.argv[1], day)
    plot_energy(sys.argv[1], ses)
    return 0


if __name__ == "__main__":
    sys.exit(main())
