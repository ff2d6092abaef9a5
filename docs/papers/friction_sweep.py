#!/usr/bin/env python3
"""The friction sweep of Zhao et al. 2015 (regular tetrahedra, docs/papers.md) with the
Python module: the scenes are made as dicts from data/scenes/papers/zhao_tetra_mu0.3.toml
with only the friction changed, run, measured with cdem.analyze, and tabulated and drawn
against the friction coefficient.

From the project root, after a build:

    PYTHONPATH=build/release/python /usr/bin/python3 docs/papers/friction_sweep.py --jobs 2

The full sweep is six runs of 1 000 grains, 4 to 7 minutes each on one core. --end-time and
--count shorten it (for a test: --end-time 0.25 --count 50 --samples 2000). Into --out
(default out/papers/friction_sweep): friction_sweep.csv, friction_sweep.png and a
checkpoint per run (mu_X/checkpoint.bin, for `cdem run --restart`).
"""
import argparse
import copy
import csv
import math
import multiprocessing
import pathlib
import sys
import time
import tomllib

import numpy as np

import cdem

ROOT = pathlib.Path(__file__).resolve().parents[2]
BASE = ROOT / "data" / "scenes" / "papers" / "zhao_tetra_mu0.3.toml"
FRICTIONS = (0.0, 0.1, 0.2, 0.3, 0.5, 0.7)


def scene_for(base, mu, out, end_time=None, count=None):
    """The base scene with friction mu on every pair (grain-grain and grain-wall)."""
    scene = copy.deepcopy(base)
    for pair in scene["interaction"]:
        pair["friction"] = mu
    scene["output"]["directory"] = str(out)
    if end_time is not None:
        scene["simulation"]["end_time"] = end_time
    if count is not None:
        scene["insertion"][0]["count"] = count
    return scene


def run_one(job):
    """Runs one scene to rest (or its end time) and measures the packing."""
    base, mu, out, args = job
    out.mkdir(parents=True, exist_ok=True)
    world = cdem.World(cdem.Scene.from_dict(scene_for(base, mu, out, args.end_time, args.count)))
    started = time.perf_counter()

    def progress(w):
        print(f"  mu = {mu:g}: t = {w.time:.3f} s, {w.particle_count} particles, "
              f"E_kin = {w.kinetic_energy:.3e} J", file=sys.stderr, flush=True)

    status = world.run(progress=progress, progress_every=30.0)
    world.checkpoint(out / "checkpoint.bin")
    analysis = cdem.analyze(world, samples=args.samples)
    return {"mu": mu, "status": status, "time": world.time, "wall": time.perf_counter() - started,
            "analysis": analysis}


def number(x):
    """analysis.json's null (not measured) as NaN, for the arrays."""
    return math.nan if x is None else float(x)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frictions", default=",".join(f"{m:g}" for m in FRICTIONS),
                        help="comma-separated friction coefficients (default: %(default)s)")
    parser.add_argument("--end-time", type=float, help="s of simulated time per run (default: the scene's 1.2)")
    parser.add_argument("--count", type=int, help="grains per run (default: the scene's 1000)")
    parser.add_argument("--samples", type=int, default=100000,
                        help="sample points per solid-fraction estimate (default: %(default)s)")
    parser.add_argument("--jobs", type=int, default=1, help="runs at once, one core each (default: 1)")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/papers/friction_sweep"),
                        help="output folder (default: %(default)s)")
    args = parser.parse_args()
    frictions = [float(m) for m in args.frictions.split(",")]
    with open(BASE, "rb") as f:
        base = tomllib.load(f)
    jobs = [(base, mu, args.out / f"mu_{mu:g}", args) for mu in frictions]
    if args.jobs > 1:
        # A fresh interpreter per worker: OpenMP's threads do not survive a fork.
        with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
            results = pool.map(run_one, jobs)
    else:
        results = [run_one(j) for j in jobs]

    # The measures as arrays, one entry per friction coefficient.
    summary = [r["analysis"]["summary"] for r in results]
    mu = np.array([r["mu"] for r in results])
    core = np.array([number(s["core_solid_fraction"]) for s in summary])
    core_se = np.array([number(s["core_standard_error"]) for s in summary])
    overall = np.array([s["overall_solid_fraction"] for s in summary])
    z = np.array([s["mean_coordination"] for s in summary])
    z_wall = np.array([s["wall_contacts_per_particle"] for s in summary])

    columns = ["mu", "status", "t_s", "wall_s", "particles", "core", "core_se", "overall", "z", "z_wall"]
    rows = [[f"{m:g}", r["status"], f"{r['time']:.3f}", f"{r['wall']:.0f}", s["particles"], f"{c:.4f}",
             f"{e:.4f}", f"{o:.4f}", f"{zz:.3f}", f"{zw:.3f}"]
            for m, r, s, c, e, o, zz, zw in zip(mu, results, summary, core, core_se, overall, z, z_wall)]
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "friction_sweep.csv", "w", newline="") as f:
        csv.writer(f).writerows([columns] + rows)
    widths = [max(len(str(x)) for x in col) for col in zip(columns, *rows)]
    for row in [columns] + rows:
        print("  ".join(str(x).rjust(w) for x, w in zip(row, widths)))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    a.errorbar(mu, core, yerr=2 * core_se, fmt="o-", label="core (± 2 standard errors)")
    a.plot(mu, overall, "s--", label="overall")
    a.set_ylabel("solid fraction")
    a.set_title("regular tetrahedra: packing density")
    b.plot(mu, z, "o-", label="particle contacts")
    b.plot(mu, z + z_wall, "s--", label="with wall contacts")
    b.set_ylabel("mean coordination number")
    b.set_title("regular tetrahedra: coordination")
    for ax in (a, b):
        ax.set_xlabel("friction coefficient mu")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "friction_sweep.png", dpi=120)
    print(f"table and chart: {args.out / 'friction_sweep.csv'}, {args.out / 'friction_sweep.png'}")


if __name__ == "__main__":
    main()
