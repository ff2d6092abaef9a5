#!/usr/bin/env python3
"""Charts of a parameter study: `plot_sweep.py DIR [--measures a,b,...]` reads DIR/summary.csv,
written by `cdem sweep`, and draws into DIR/charts/ one PARAMETER.png for each parameter but
the seed: the physical measures (core solid fraction, coordination, load-bearing
coordination, fabric anisotropy, the shape's order parameter; or those of --measures) against
that parameter, one line for each setting of the other parameters. Two error bars apart: the
standard deviation over the seeds (wide caps) and the sampling error of the mean (narrow caps,
offset), where the measure has one. Needs matplotlib (Debian: python3-matplotlib)."""
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit("plot_sweep.py needs matplotlib (Debian: python3-matplotlib)")


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


DEFAULT_MEASURES = ["core_solid_fraction", "mean_coordination", "mechanical_coordination", "fabric_anisotropy",
                    "order"]
TITLES = {"core_solid_fraction": "core solid fraction", "mean_coordination": "contacts per particle",
          "mechanical_coordination": "load-bearing coordination",
          "fabric_anisotropy": "fabric anisotropy", "order": "order parameter of the shape"}


def main(folder, wanted=None):
    with open(os.path.join(folder, "summary.csv"), newline="") as f:
        reader = csv.reader(f)
        head = next(reader)
        rows = list(reader)
    if not rows:
        return
    axes = head[: head.index("count")]
    measures = [h[: -len("_mean")] for h in head if h.endswith("_mean")]
    col = {h: i for i, h in enumerate(head)}
    if wanted:
        unknown = [m for m in wanted if m not in measures]
        if unknown:
            sys.exit(f"plot_sweep.py: no measure {', '.join(unknown)} in summary.csv; it has: {', '.join(measures)}")
        shown = wanted
    else:
        shown = [m for m in DEFAULT_MEASURES if m in measures and any(r[col[m + "_mean"]] for r in rows)]
    if not shown:
        return
    os.makedirs(os.path.join(folder, "charts"), exist_ok=True)
    for axis in axes:
        others = [a for a in axes if a != axis]
        labels = list(dict.fromkeys(r[col[axis]] for r in rows))
        numeric = all(not math.isnan(number(v)) for v in labels)
        position = {v: (number(v) if numeric else k) for k, v in enumerate(labels)}
        lines = {}
        for r in rows:
            lines.setdefault(tuple(r[col[a]] for a in others), []).append(r)
        ncols = min(4, len(shown))
        nrows = math.ceil(len(shown) / ncols)
        fig, panels = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 2.8 * nrows), squeeze=False)
        for p, m in zip(panels.flat, shown):
            for key, group in lines.items():
                group = sorted(group, key=lambda r: position[r[col[axis]]])
                x = [position[r[col[axis]]] for r in group]
                y = [number(r[col[m + "_mean"]]) for r in group]
                spread = [number(r[col[m + "_std"]]) for r in group]
                spread = [0.0 if math.isnan(e) else e for e in spread]
                label = ", ".join(f"{a} = {v}" for a, v in zip(others, key)) or None
                line = p.errorbar(x, y, yerr=spread, fmt="o-", ms=4, capsize=4, label=label)
                if m + "_sampling" in col:
                    sampling = [number(r[col[m + "_sampling"]]) for r in group]
                    sampling = [0.0 if math.isnan(e) else e for e in sampling]
                    dx = 0.01 * (max(x) - min(x) if len(x) > 1 and max(x) > min(x) else 1.0)
                    p.errorbar([v + dx for v in x], y, yerr=sampling, fmt="none", capsize=1.5, elinewidth=0.8,
                               color=line[0].get_color())
            p.set_title(TITLES.get(m, m), fontsize=8)
            p.set_xlabel(axis, fontsize=8)
            p.tick_params(labelsize=7)
            if not numeric:
                p.set_xticks(range(len(labels)))
                p.set_xticklabels(labels, rotation=30, ha="right")
            p.grid(alpha=0.3)
        for p in list(panels.flat)[len(shown):]:
            p.axis("off")
        if others and len(lines) > 1:
            panels.flat[0].legend(fontsize=6)
        counts = sorted({r[col["count"]] for r in rows})
        fig.suptitle(f"{os.path.basename(os.path.normpath(folder))} against {axis}: seeds per point "
                     f"{', '.join(counts)}; wide bars their standard deviation, narrow the sampling error",
                     fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(folder, "charts", f"{axis}.png"), dpi=100)
        plt.close(fig)


if __name__ == "__main__":
    args = sys.argv[1:]
    wanted = None
    if len(args) == 3 and args[1] == "--measures":
        wanted = [m for m in args[2].split(",") if m]
        args = args[:1]
    if len(args) != 1:
        sys.exit("usage: plot_sweep.py DIR [--measures a,b,...]   (the folder of a `cdem sweep`)")
    main(args[0], wanted)
