#!/usr/bin/python3
"""Charts of the stability suites: stability against cost for each contact-point method.

Usage: /usr/bin/python3 docs/plot_stability.py docs/stability/stability.csv [--tables]
Reads the CSVs written by `cdem stability` and writes stability.png beside them, and, when
limits.csv (the near-limit suite) is there too, limits.png. With --tables it also prints
the Markdown tables of docs/stability.md.
"""
import csv
import statistics
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {
    "crowned": "crowned point (default)",
    "face_centroid": "face centroid (depth-weighted)",
    "face_centroid_area": "face centroid (area, as in the paper)",
    "epa": "EPA witness point",
    "bullet_manifold": "Bullet's 4-point manifold",
}


def main(path):
    rows = list(csv.DictReader(open(path)))
    by_method = defaultdict(list)
    for r in rows:
        by_method[r["method"]].append(r)
    cases = list(dict.fromkeys(r["case"] for r in rows))

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 5))
    for method, rs in by_method.items():
        # Cost: the suite's mean narrow-phase and wall time per touching contact per step.
        cost = sum(float(r["us_per_contact"]) for r in rs) / len(rs)
        passed = sum(int(r["passed"]) for r in rs) / len(rs)
        ax1.scatter(cost, passed, s=80)
        ax1.annotate(LABELS.get(method, method), (cost, passed), textcoords="offset points",
                     xytext=(6, 6))
    ax1.set_xlabel("cost: narrow phase + walls per contact per step (µs)")
    ax1.set_ylabel("fraction of the suite's cases passed")
    ax1.set_ylim(-0.05, 1.1)
    ax1.margins(x=0.45)
    ax1.grid(alpha=0.3)
    ax1.set_title("Stability against cost")

    width = 0.8 / len(by_method)
    for k, (method, rs) in enumerate(by_method.items()):
        tilt = {r["case"]: max(float(r["tilt_deg"]), 1e-6) for r in rs}
        xs = [i + (k - len(by_method) / 2 + 0.5) * width for i in range(len(cases))]
        ax2.bar(xs, [tilt[c] for c in cases], width=width, label=LABELS.get(method, method))
    ax2.axhline(0.5, color="k", lw=0.8, ls="--")
    ax2.text(len(cases) - 0.5, 0.55, "0.5° bound", ha="right")
    ax2.set_yscale("log")
    ax2.set_xticks(range(len(cases)))
    ax2.set_xticklabels(cases, rotation=45, ha="right")
    ax2.set_ylabel("largest tilt of the watched particle over the run (°)")
    ax2.set_title("Tilt per case (incline_tip must tip)")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    out = Path(path).with_name("stability.png")
    fig.savefig(out, dpi=110)
    print(out)
    limits = Path(path).with_name("limits.csv")
    if limits.exists():
        plot_limits(limits)


def plot_limits(path):
    """The near-limit suite: each method's cases passed against its cost, per collision
    time, and a map of every case's verdict (the hard landings, charted beside the suite,
    are in the map but not in the count)."""
    every = list(csv.DictReader(open(path)))
    rows = [r for r in every if r["family"] != "impact"]
    methods = list(dict.fromkeys(r["method"] for r in rows))
    times = list(dict.fromkeys(r["collision_time"] for r in rows))
    cases = list(dict.fromkeys(r["case"] for r in rows))
    verdict = {(r["method"], r["collision_time"], r["case"]): r["passed"] == "1" for r in every}
    mapped = list(dict.fromkeys(r["case"] for r in every))

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(16, 6.5), gridspec_kw={"width_ratios": [1, 2]})
    markers = "os^vD"
    for k, tc in enumerate(times):
        for m in methods:
            rs = [r for r in rows if r["method"] == m and r["collision_time"] == tc]
            if not rs:
                continue
            # The median: the undamped bodies touch in few steps, so their cost per contact
            # carries the step's fixed costs.
            cost = statistics.median(float(r["us_per_contact"]) for r in rs)
            passed = sum(r["passed"] == "1" for r in rs)
            ax1.scatter(cost, passed, marker=markers[k % len(markers)], s=60,
                        label=f"t_c {float(tc):g} s" if m == methods[0] else None,
                        color=f"C{k}")
            ax1.annotate(m, (cost, passed), textcoords="offset points", xytext=(5, 3), fontsize=7)
    ax1.set_xlabel("cost: narrow phase + walls per contact per step, median over the cases (µs)")
    ax1.set_ylabel(f"cases passed (of {len(cases)})")
    ax1.set_ylim(-0.5, len(cases) + 0.5)
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    ax1.set_title("Near-limit suite: passed against cost")

    labels = [f"{m}, t_c {float(tc):g}" for m in methods for tc in times]
    grid = [[1.0 if verdict.get((m, tc, c), False) else 0.0 for c in mapped] for m in methods for tc in times]
    ax2.imshow(grid, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
    ax2.set_yticks(range(len(labels)))
    ax2.set_yticklabels(labels, fontsize=7)
    ax2.set_xticks(range(len(mapped)))
    ax2.set_xticklabels(mapped, rotation=60, ha="right", fontsize=7)
    for y in range(len(times), len(labels), len(times)):
        ax2.axhline(y - 0.5, color="k", lw=0.8)
    ax2.set_title("Every case: passed (green) or failed (red)")
    fig.tight_layout()
    out = Path(path).with_name("limits.png")
    fig.savefig(out, dpi=110)
    print(out)


def print_tables(path):
    """Per method: cases passed, mean cost per contact, and the cases it failed."""
    rows = list(csv.DictReader(open(path)))
    methods = list(dict.fromkeys(r["method"] for r in rows))
    cases = list(dict.fromkeys(r["case"] for r in rows))
    print("| method | passed | µs per contact | failed |")
    print("|---|---|---|---|")
    for m in methods:
        rs = [r for r in rows if r["method"] == m]
        cost = sum(float(r["us_per_contact"]) for r in rs) / len(rs)
        failed = ", ".join(f"{r['case']} ({r['failure']})" for r in rs if r["passed"] != "1")
        print(f"| `{m}` | {sum(r['passed'] == '1' for r in rs)} of {len(cases)} | {cost:.2f} | {failed or '-'} |")
    limits = Path(path).with_name("limits.csv")
    if not limits.exists():
        return
    every = list(csv.DictReader(open(limits)))
    rows = [r for r in every if r["family"] != "impact"]
    times = list(dict.fromkeys(r["collision_time"] for r in rows))
    cases = list(dict.fromkeys(r["case"] for r in rows))
    print()
    print("| method | " + " | ".join(f"t_c = {float(t):g} s" for t in times) + " | µs per contact (median) |")
    print("|---|" + "---|" * (len(times) + 1))
    for m in methods:
        cells = []
        for t in times:
            rs = [r for r in rows if r["method"] == m and r["collision_time"] == t]
            cells.append(f"{sum(r['passed'] == '1' for r in rs)} of {len(cases)}" if rs else "-")
        rs = [r for r in rows if r["method"] == m]
        cost = statistics.median(float(r["us_per_contact"]) for r in rs) if rs else float("nan")
        print(f"| `{m}` | " + " | ".join(cells) + f" | {cost:.2f} |")
    print()
    print("| method | t_c (s) | failed |")
    print("|---|---|---|")
    for m in methods:
        for t in times:
            failed = [f"{r['case']} ({r['failure']})" for r in rows
                      if r["method"] == m and r["collision_time"] == t and r["passed"] != "1"]
            if failed:
                print(f"| `{m}` | {float(t):g} | " + ", ".join(failed) + " |")
    undamped = [r for r in every if r["outcome"] == "conserve"]
    if not undamped:
        return
    names = list(dict.fromkeys(r["case"] for r in undamped))
    drift = {(r["method"], r["collision_time"], r["case"]): float(r["energy_error"]) for r in undamped}
    print()
    print("| method | t_c (s) | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    for m in methods:
        for t in times:
            cells = [f"{drift[(m, t, c)]:.1e}" if (m, t, c) in drift else "-" for c in names]
            print(f"| `{m}` | {float(t):g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--tables"]
    csv_path = args[0] if args else "docs/stability/stability.csv"
    main(csv_path)
    if "--tables" in sys.argv[1:]:
        print_tables(csv_path)
