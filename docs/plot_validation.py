#!/usr/bin/python3
"""Chart of `cdem validate-detection` output: depth error and normal error per pair type.

Usage: /usr/bin/python3 docs/plot_validation.py (Debian's python3 with python3-matplotlib) [CSV] [PNG]
(defaults: docs/validation/detection_validation.csv -> docs/validation/detection_validation.png)
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else "docs/validation/detection_validation.csv"
    dst = sys.argv[2] if len(sys.argv) > 2 else src.rsplit(".", 1)[0] + ".png"
    rows = [r for r in csv.DictReader(open(src)) if int(r["compared"]) > 0]
    pairs = sorted({r["pair"] for r in rows}, key=lambda p: [r["pair"] for r in rows].index(p))
    refs = ["exact", "bullet"]
    colours = {"exact": "tab:blue", "bullet": "tab:orange"}
    floor = 1e-17  # so that exact zeros show on a log axis

    fig, axes = plt.subplots(1, 4, figsize=(19, 0.32 * len(pairs) + 1.5), sharey=True)
    y = range(len(pairs))
    for k, ref in enumerate(refs):
        by_pair = {r["pair"]: r for r in rows if r["reference"] == ref}
        off = [i + (k - 0.5) * 0.38 for i in y]
        def col(name):
            return [max(float(by_pair[p][name]), floor) if p in by_pair else float("nan") for p in pairs]
        axes[0].barh(off, col("depth_err_p99"), height=0.36, color=colours[ref], label=ref)
        axes[1].barh(off, col("angle_p99_deg"), height=0.36, color=colours[ref], label=ref)
        dis = [int(by_pair[p]["overlap_disagree"]) / int(by_pair[p]["compared"]) if p in by_pair
               else float("nan") for p in pairs]
        axes[2].barh(off, dis, height=0.36, color=colours[ref], label=ref)
        axes[3].barh(off, col("point_err_p99"), height=0.36, color=colours[ref], label=ref)
    axes[0].set_xscale("log")
    axes[0].set_xlabel("99th percentile |depth error| / particle size")
    axes[1].set_xscale("symlog", linthresh=1e-6)
    axes[1].set_xlabel("99th percentile normal error (degrees)")
    axes[2].set_xlabel("fraction of poses where touching disagrees")
    axes[3].set_xscale("log")
    axes[3].set_xlabel("99th percentile |contact point error| / size")
    axes[0].set_yticks(list(y))
    axes[0].set_yticklabels(pairs)
    axes[0].invert_yaxis()
    axes[3].legend(loc="lower right")
    fig.suptitle("convex-dem narrow phase against exact answers and Bullet's own pipeline")
    fig.tight_layout()
    fig.savefig(dst, dpi=110)
    print(dst)


if __name__ == "__main__":
    main()
