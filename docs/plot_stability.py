#!/usr/bin/python3
"""Chart of the stability suite: stability against cost for each contact-point method.

Usage: /usr/bin/python3 docs/plot_stability.py docs/stability/stability.csv
Reads the CSV written by `cdem stability` and writes stability.png beside it.
"""
import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {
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


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/stability/stability.csv")
