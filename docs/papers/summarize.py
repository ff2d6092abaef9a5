#!/usr/bin/env python3
"""Tables and charts of the paper reproductions, from docs/papers/NAME/analysis.json and
run_report.json (written by docs/papers/run.sh). Run from the project root:
    /usr/bin/python3 docs/papers/summarize.py
Writes docs/papers/summary.csv, summary.md (the table of docs/papers.md), and friction.png, tetra_shape.png, aspect.png and
spheres_radial.png in docs/papers/."""
import csv
import glob
import json
import math
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def load():
    rows = {}
    for path in sorted(glob.glob(os.path.join(HERE, "*", "analysis.json"))):
        name = os.path.basename(os.path.dirname(path))
        with open(path) as f:
            a = json.load(f)
        report_path = os.path.join(os.path.dirname(path), "run_report.json")
        report = {}
        if os.path.exists(report_path):
            with open(report_path) as f:
                report = json.load(f)
        made_with = os.path.join(os.path.dirname(path), "made_with.txt")
        commit = open(made_with).read().strip() if os.path.exists(made_with) else ""
        s = a["summary"]
        t = s["contact_types"]
        total = max(1, sum(t.values()))
        rows[name] = {
            "name": name,
            "particles": s["particles"],
            "status": report.get("status", ""),
            # Packings made before the normal force was clamped at zero (db776b9) have no
            # made_with.txt.
            "commit": commit or "unclamped law",
            "settled_at_s": report.get("settled_at_s"),
            "steps": report.get("steps"),
            "wall_s": report.get("run_wall_s"),
            "particle_steps_per_s": report.get("particle_steps_per_s"),
            "largest_overlap": report.get("largest_overlap_fraction"),
            # Kinetic energy over sum(m g d), the settling criterion's measure (masses from
            # the grains' density 2500 kg/m^3 and the mean equivalent diameter).
            "ke_ratio": report.get("kinetic_energy_J", 0.0)
            / (s["particles"] * 2500 * math.pi / 6 * s["mean_diameter_m"] ** 4 * 9.81),
            "core": s["core_solid_fraction"],
            "core_se": s["core_standard_error"],
            "overall": s["overall_solid_fraction"],
            "bed_height_d": s["bed_top_m"] / s["mean_diameter_m"],
            "z": s["mean_coordination"],
            "wall_z": s["wall_contacts_per_particle"],
            "face_face": t["face_face"] / total,
            "edge_face": t["edge_face"] / total,
            "edge_edge": t["edge_edge"] / total,
            "point": t["point"] / total,
            "p2_vertical_1": s["p2_vertical"][0],
            "p2_vertical_3": s["p2_vertical"][2],
            "cubatic": s["cubatic"],
            "analysis": a,
        }
    return rows


def value(name):
    m = re.search(r"([0-9.]+)$", name)
    return float(m.group(1)) if m else None


def main():
    rows = load()
    keys = [k for k in next(iter(rows.values())).keys() if k != "analysis"] if rows else []
    with open(os.path.join(HERE, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows.values():
            w.writerow({k: (f"{r[k]:.5g}" if isinstance(r[k], float) else r[k]) for k in keys})

    # Zhao 2015: friction sweep of regular tetrahedra.
    mu = sorted((value(n[len("zhao_tetra_mu"):]), r) for n, r in rows.items() if n.startswith("zhao_tetra_mu"))
    if mu:
        fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
        x = [m for m, _ in mu]
        a.errorbar(x, [r["core"] for _, r in mu], yerr=[2 * r["core_se"] for _, r in mu], fmt="o-", label="cdem, core")
        a.plot(x, [r["overall"] for _, r in mu], "s--", label="cdem, overall")
        a.plot([0], [0.71], "k*", ms=12, label="Zhao 2015, extrapolated to mu = 0")
        a.axhspan(0.74, 0.78, color="tab:green", alpha=0.15, label="Jaoshvili 2010: 0.76 ± 0.02 (dice, shaken)")
        a.axhspan(0.51, 0.64, color="tab:orange", alpha=0.12, label="Baker & Kudrolli 2010: 0.51 to 0.64")
        a.set_xlabel("friction coefficient mu")
        a.set_ylabel("solid fraction")
        a.set_title("regular tetrahedra: packing density")
        a.legend(fontsize=7)
        b.plot(x, [r["z"] for _, r in mu], "o-", label="particle contacts")
        b.plot(x, [r["z"] + r["wall_z"] for _, r in mu], "s--", label="with wall contacts")
        b.set_xlabel("friction coefficient mu")
        b.set_ylabel("mean coordination number")
        b.set_title("regular tetrahedra: coordination")
        b.legend(fontsize=8)
        for ax in (a, b):
            ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(HERE, "friction.png"), dpi=120)
        plt.close(fig)

    # Zhao 2015: height ratio and eccentricity at mu = 0.3.
    regular = rows.get("zhao_tetra_mu0.3")
    if regular:
        fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
        for ax, prefix, base, label in ((a, "zhao_tetra_h", 1.0, "height ratio"),
                                        (b, "zhao_tetra_e", 0.0, "eccentricity")):
            pts = sorted([(value(n[len(prefix):]), r) for n, r in rows.items() if n.startswith(prefix)] + [(base, regular)])
            ax.errorbar([p for p, _ in pts], [r["core"] for _, r in pts], yerr=[2 * r["core_se"] for _, r in pts],
                        fmt="o-", label="core solid fraction")
            ax.set_xlabel(label)
            ax.set_title(f"tetrahedra, mu = 0.3: {label}")
            ax.grid(alpha=0.3)
            ax2 = ax.twinx()
            ax2.plot([p for p, _ in pts], [r["z"] for _, r in pts], "s--", color="tab:red", label="coordination")
            ax2.set_ylabel("mean coordination", color="tab:red")
        a.set_ylabel("core solid fraction")
        fig.tight_layout()
        fig.savefig(os.path.join(HERE, "tetra_shape.png"), dpi=120)
        plt.close(fig)

    # Seelen 2018 shapes against aspect ratio, spheres at 1.
    fig, ax = plt.subplots(figsize=(7, 4.5))
    sphere = rows.get("spheres")
    for prefix, label, marker in (("seelen_cuboid_", "cuboids a x a x r a", "s"),
                                  ("seelen_cylinder_", "cylinders, length / diameter", "o"),
                                  ("seelen_ellipsoid_", "spheroids c / a", "^")):
        pts = sorted((value(n[len(prefix):]), r) for n, r in rows.items() if n.startswith(prefix))
        if prefix == "seelen_ellipsoid_" and sphere:
            pts = sorted(pts + [(1.0, sphere)])
        if pts:
            ax.errorbar([p for p, _ in pts], [r["core"] for _, r in pts], yerr=[2 * r["core_se"] for _, r in pts],
                        marker=marker, ls="-", label=label)
    for name, label in (("seelen_sand", "sand"), ("seelen_woodchips", "woodchips")):
        if name in rows:
            ax.axhline(rows[name]["core"], ls=":", lw=1, color="grey")
            ax.text(0.32, rows[name]["core"] + 0.003, label, fontsize=8, color="grey")
    ax.axvline(0.6, color="tab:green", lw=0.8, ls="--")
    ax.axvline(1.8, color="tab:green", lw=0.8, ls="--")
    ax.text(0.62, 0.5, "Zhou 2011 peaks\n(spheroids)", fontsize=7, color="tab:green")
    ax.axvspan(0.85, 0.95, color="tab:blue", alpha=0.1)
    ax.set_xscale("log")
    ax.set_xlabel("aspect ratio")
    ax.set_ylabel("core solid fraction")
    ax.set_title("poured, mu = 0.3: packing density against aspect ratio")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.subplots_adjust(left=0.11, right=0.97, top=0.92, bottom=0.12)
    fig.savefig(os.path.join(HERE, "aspect.png"), dpi=120)
    plt.close(fig)

    if sphere:
        prof = sphere["analysis"]["radial_profile"]
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(prof["distance_from_wall_d"], prof["solid_fraction"], "-")
        ax.axhline(sphere["core"], color="grey", ls="--", lw=0.8, label=f"core {sphere['core']:.3f}")
        ax.set_xlabel("distance from the wall / d")
        ax.set_ylabel("solid fraction")
        ax.set_title("spheres: radial profile over the core's height")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(HERE, "spheres_radial.png"), dpi=120)
        plt.close(fig)

    # The table of docs/papers.md.
    lines = ["| scene | N | end | wall time | core φ ± SE | overall φ | Z | wall Z | face-face | "
             "P2 vert. (axis 1 / 3) | cubatic | largest overlap | made with |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows.values():
        end = f"settled {r['settled_at_s']:.2f} s" if r["settled_at_s"] is not None else f"end, KE {r['ke_ratio']:.1g}"
        lines.append(f"| {r['name']} | {r['particles']} | {end} | {r['wall_s']:.0f} s | {r['core']:.3f} ± {r['core_se']:.3f} | "
                     f"{r['overall']:.3f} | {r['z']:.2f} | {r['wall_z']:.2f} | {100 * r['face_face']:.0f} % | "
                     f"{r['p2_vertical_1']:+.2f} / {r['p2_vertical_3']:+.2f} | {r['cubatic']:.2f} | "
                     f"{100 * r['largest_overlap']:.1f} % | {r['commit']} |")
    table = "\n".join(lines) + "\n"
    with open(os.path.join(HERE, "summary.md"), "w") as f:
        f.write(table)
    # And into docs/papers.md, between its markers.
    page = os.path.join(os.path.dirname(HERE), "papers.md")
    begin, end = "<!-- summary table: summarize.py writes it -->\n", "<!-- end of the summary table -->"
    with open(page) as f:
        text = f.read()
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        with open(page, "w") as f:
            f.write(head + begin + table + end + rest.split(end, 1)[1])

    for r in rows.values():
        print(f"{r['name']:<22} N={r['particles']:<5} {r['status']:<9} settled {r['settled_at_s']} s "
              f"wall {r['wall_s']:.0f} s  core {r['core']:.4f}±{r['core_se']:.4f} overall {r['overall']:.4f} "
              f"Z {r['z']:.2f} wallZ {r['wall_z']:.2f} H {r['bed_height_d']:.1f} d  overlap {r['largest_overlap']:.4f} "
              f"KE/mgd {r['ke_ratio']:.2g}")


if __name__ == "__main__":
    main()
