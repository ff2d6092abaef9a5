#!/usr/bin/env python3
"""Plots of a packing's analysis: `plot_packing.py DIR` reads the CSV files and
analysis.json that `cdem analyze` wrote into DIR and writes profiles.png, order.png and
coordination.png there. Bands and bars are standard errors; bins marked sparse (too little
space or too few particles to mean anything, see analysis.json) are left out. A plot with
nothing to show says why. Needs matplotlib (Debian: python3-matplotlib)."""
import csv
import json
import math
import os
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else {}


def dense(table):
    """The rows not marked sparse, as lists per column."""
    keep = [i for i, s in enumerate(table.get("sparse", [])) if s == 0]
    return {k: [v[i] for i in keep] for k, v in table.items()}, len(table.get("sparse", [])) - len(keep)


def say(ax, text):
    ax.text(0.5, 0.5, "\n".join(textwrap.fill(t, 55) for t in text.split("\n")), ha="center",
            va="center", fontsize=8, transform=ax.transAxes)


def main(folder):
    doc = {}
    analysis = os.path.join(folder, "analysis.json")
    if os.path.exists(analysis):
        with open(analysis) as f:
            doc = json.load(f)
    summary = doc.get("summary", {})
    core = summary.get("core", {})
    title = doc.get("scene_name") or os.path.basename(os.path.dirname(os.path.abspath(folder))) or folder
    # Whether the bed was at rest, on every figure: a still-moving bed's measures are marked.
    state = summary.get("state", {})
    if state:
        title += (" (at rest)" if summary.get("settled") else
                  f" (NOT AT REST: kinetic energy {state.get('kinetic_energy_ratio', float('nan')):.2g} of "
                  f"sum m g d, limit {state.get('energy_ratio_limit', float('nan')):.2g})")
    radial_reason = doc.get("radial_profile", {}).get("reason")

    radial, radial_left = dense(read(os.path.join(folder, "radial_fraction.csv")))
    axial, axial_left = dense(read(os.path.join(folder, "axial_fraction.csv")))
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for ax, table, key, left in ((a, radial, "distance_from_wall_d", radial_left),
                                 (b, axial, "height_d", axial_left)):
        x = table.get(key, [])
        if x:
            phi, se = table["solid_fraction"], table["standard_error"]
            ax.fill_between(x, [p - s for p, s in zip(phi, se)], [p + s for p, s in zip(phi, se)],
                            alpha=0.3, lw=0, label="± standard error")
            ax.plot(x, phi, "-", lw=1.2)
        if left:
            ax.annotate(f"{left} sparse bins left out", (0.02, 0.03), xycoords="axes fraction", fontsize=8)
    if radial_reason:
        say(a, "not measured:\n" + radial_reason)
    a.set_xlabel("distance from the wall / d")
    a.set_title("radial profile (core height)")
    b.set_xlabel("height / d")
    b.set_title("axial profile (whole cross-section)")
    for ax in (a, b):
        ax.set_ylabel("solid fraction")
        if core.get("measured"):
            phi, se = core["solid_fraction"], core["standard_error"]
            ax.axhline(phi, color="grey", ls="--", lw=0.8, label=f"core {phi:.3f} ± {se:.3f}")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="lower right", fontsize=8)
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
    if not core.get("measured", True):
        fig.text(0.5, 0.005, textwrap.fill("core not measured: " + core.get("reason", ""), 150),
                 ha="center", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(os.path.join(folder, "profiles.png"), dpi=120)
    plt.close(fig)

    order, order_left = dense(read(os.path.join(folder, "radial_order.csv")))
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    x = order.get("distance_from_wall_d", [])
    # Polyhedra: principal axes by ascending moment; cylinders, ellipsoids: x, y, z (z the
    # symmetry axis).
    names = ["axis 1", "axis 2", "axis 3"]
    for ax, which in ((a, "vertical"), (b, "wall")):
        for k in range(3):
            y = order.get(f"p2_{which}_{k + 1}", [])
            err = [0 if math.isnan(e) else e for e in order.get(f"p2_{which}_{k + 1}_error", [])]
            if y:
                ax.errorbar(x, y, yerr=err, fmt="-o", ms=2.5, capsize=2, lw=1, label=names[k])
        if not x:
            say(ax, "not measured:\n" + radial_reason if radial_reason else "no bin holds enough particles")
        elif order_left:
            ax.annotate(f"{order_left} bins of too few particles left out", (0.02, 0.03),
                        xycoords="axes fraction", fontsize=8)
    a.set_title("P2 with the vertical (± standard error)")
    b.set_title("P2 with the wall normal (± standard error)")
    for ax in (a, b):
        ax.axhline(0, color="grey", lw=0.8)
        ax.set_xlabel("distance from the wall / d")
        ax.set_ylim(-0.55, 1.0)
        ax.grid(alpha=0.3)
    a.set_ylabel("P2 (1 aligned, 0 random, -1/2 square)")
    if x:
        a.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "order.png"), dpi=120)
    plt.close(fig)

    coordination = read(os.path.join(folder, "coordination.csv"))
    shapes = summary.get("by_shape", [])
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(14, 4))
    a.bar(coordination.get("contacts", []), coordination.get("fraction", []), width=0.8)
    a.set_xlabel("particle contacts")
    a.set_ylabel("fraction of particles")
    mean = summary.get("mean_coordination")
    a.set_title(f"coordination (mean {mean:.2f})" if mean is not None else "coordination")
    if shapes:
        labels = [s["shape"] for s in shapes]
        err = [s["coordination_error"] or 0 for s in shapes]
        b.bar(labels, [s["mean_coordination"] for s in shapes], yerr=err, capsize=3)
        b.set_ylabel("particle contacts per particle")
        b.set_title("by shape (± standard error)")
        b.tick_params(axis="x", labelrotation=30)
    types = summary.get("contact_types", {})
    if types:
        c.bar([k.replace("_", "-") for k in types], list(types.values()))
        c.set_ylabel("contacts")
        c.set_title("contacts by type")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "coordination.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_packing.py DIR (the output folder of cdem analyze)")
    main(sys.argv[1])
