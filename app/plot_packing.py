#!/usr/bin/env python3
"""Plots of a packing's analysis: `plot_packing.py DIR` reads the CSV files that
`cdem analyze` wrote into DIR and writes profiles.png, order.png and coordination.png there.
Needs matplotlib (Debian: python3-matplotlib)."""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else {}


def main(folder):
    summary = {}
    analysis = os.path.join(folder, "analysis.json")
    if os.path.exists(analysis):
        with open(analysis) as f:
            summary = json.load(f).get("summary", {})
    core = summary.get("core_solid_fraction")
    title = os.path.basename(os.path.dirname(os.path.abspath(folder))) or folder

    radial = read(os.path.join(folder, "radial_fraction.csv"))
    axial = read(os.path.join(folder, "axial_fraction.csv"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    a.plot(radial["distance_from_wall_d"], radial["solid_fraction"], "-", lw=1.2)
    a.set_xlabel("distance from the wall / d")
    a.set_ylabel("solid fraction")
    a.set_title("radial profile (core height)")
    b.plot(axial["height_d"], axial["solid_fraction"], "-", lw=1.2)
    b.set_xlabel("height / d")
    b.set_ylabel("solid fraction")
    b.set_title("axial profile (whole cross-section)")
    for ax in (a, b):
        if core is not None:
            ax.axhline(core, color="grey", ls="--", lw=0.8, label=f"core {core:.3f}")
            ax.legend(loc="lower right")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "profiles.png"), dpi=120)
    plt.close(fig)

    order = read(os.path.join(folder, "radial_order.csv"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    x = order["distance_from_wall_d"]
    keep = [i for i, n in enumerate(order["particles"]) if n > 0]
    # Polyhedra: principal axes by ascending moment; cylinders, ellipsoids: x, y, z (z the
    # symmetry axis).
    names = ["axis 1", "axis 2", "axis 3"]
    for k in range(3):
        a.plot([x[i] for i in keep], [order[f"p2_vertical_{k + 1}"][i] for i in keep], "-o", ms=2.5, label=names[k])
        b.plot([x[i] for i in keep], [order[f"p2_wall_{k + 1}"][i] for i in keep], "-o", ms=2.5, label=names[k])
    a.set_title("P2 with the vertical")
    b.set_title("P2 with the wall normal")
    for ax in (a, b):
        ax.axhline(0, color="grey", lw=0.8)
        ax.set_xlabel("distance from the wall / d")
        ax.set_ylim(-0.55, 1.0)
        ax.grid(alpha=0.3)
    a.set_ylabel("P2 (1 aligned, 0 random, -1/2 square)")
    a.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "order.png"), dpi=120)
    plt.close(fig)

    coordination = read(os.path.join(folder, "coordination.csv"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    a.bar(coordination["contacts"], coordination["fraction"], width=0.8)
    a.set_xlabel("particle contacts")
    a.set_ylabel("fraction of particles")
    mean = summary.get("mean_coordination")
    a.set_title(f"coordination (mean {mean:.2f})" if mean is not None else "coordination")
    types = summary.get("contact_types", {})
    if types:
        b.bar([k.replace("_", "-") for k in types], list(types.values()))
        b.set_ylabel("contacts")
        b.set_title("contacts by type")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "coordination.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_packing.py DIR (the output folder of cdem analyze)")
    main(sys.argv[1])
