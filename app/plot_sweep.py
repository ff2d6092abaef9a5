#!/usr/bin/env python3
"""Charts of a parameter study: `plot_sweep.py DIR` reads DIR/summary.csv, written by
`cdem sweep`, and draws into DIR/charts/ one PARAMETER.png for each parameter but the seed:
every measure that varies against that parameter, one line for each setting of the other
parameters. Error bars are the standard deviation over the seeds; with one seed, the core
solid fraction's bars are its sampling standard error. Needs matplotlib (Debian:
python3-matplotlib)."""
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


def main(folder):
    with open(os.path.join(folder, "summary.csv"), newline="") as f:
        reader = csv.reader(f)
        head = next(reader)
        rows = list(reader)
    if not rows:
        return
    axes = head[: head.index("count")]
    measures = [h[: -len("_mean")] for h in head if h.endswith("_mean")]
    col = {h: i for i, h in enumerate(head)}
    # Only what varies is worth a panel.
    shown = [m for m in measures
             if len({r[col[m + "_mean"]] for r in rows if r[col[m + "_mean"]]}) > 1]
    if not shown:
        shown = [m for m in measures if any(r[col[m + "_mean"]] for r in rows)]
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
                err = [number(r[col[m + "_std"]]) for r in group]
                if m == "core_solid_fraction" and all(math.isnan(e) for e in err) and "core_standard_error_mean" in col:
                    err = [number(r[col["core_standard_error_mean"]]) for r in group]
                err = [0.0 if math.isnan(e) else e for e in err]
                label = ", ".join(f"{a} = {v}" for a, v in zip(others, key)) or None
                p.errorbar(x, y, yerr=err, fmt="o-", ms=4, capsize=3, label=label)
            p.set_title(m, fontsize=9)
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
        fig.suptitle(f"{os.path.basename(os.path.normpath(folder))}: against {axis} "
                     f"(seeds per point: {', '.join(counts)}; bars: standard deviation over them)", fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(folder, "charts", f"{axis}.png"), dpi=100)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_sweep.py DIR   (the folder of a `cdem sweep`)")
    main(sys.argv[1])
