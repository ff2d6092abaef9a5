#!/usr/bin/env python3
"""A vessel of triangles against the analytic one: data/scenes/first_scene.toml (400 cubes
poured into a cylinder 4 cm across) in its [vessel], and in cylinders of 64 and 256 facets
read as [[wall]]s, over several seeds. Each meshed packing is measured by `cdem analyze` in
its own walls and, as a check, in the analytic vessel of the same radius; the table compares
the core solid fraction and the coordination (overall and away from the walls) with the
seed-to-seed spread.

    python3 docs/mesh_walls/study.py [--cdem PATH] [--out DIR] [--seeds 1 2 3] [--jobs 2]

Writes DIR/results.csv and DIR/summary.md (DIR: out/mesh_walls_study)."""
import argparse
import concurrent.futures
import csv
import json
import os
import re
import statistics
import subprocess
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
VESSEL = re.compile(r"^\[vessel\]\n(?:[^\[\n].*\n|\n)*", re.M)


def vessels(out):
    """Name -> the scene's walls: the analytic vessel, or a mesh of n facets of its size."""
    yield "analytic", None
    for n in (64, 256):
        path = os.path.join(out, f"cylinder_{n}.obj")
        subprocess.run([sys.executable, os.path.join(ROOT, "data", "walls", "make_walls.py"), "cylinder", "0.02",
                        "0.12", str(n), path], check=True)
        yield f"facets_{n}", path


def scene_text(base, walls, seed, folder):
    text = base.replace("seed = 1\n", f"seed = {seed}\n")
    text = re.sub(r'^directory = .*$', f'directory = "{folder}"', text, flags=re.M)
    if walls:
        text = VESSEL.sub(f'[[wall]]\nfile = "{walls}"\nmaterial = "glass"\n\n', text)
    return text


def analysis_scene(packing):
    """The packing in the analytic vessel: its [[wall]] swapped for the [vessel], its saved
    wall contacts left out (the world finds them again)."""
    text = open(packing).read()
    text = re.sub(r'^\[\[wall\]\]\n(?:[^\[\n].*\n)*', '[vessel]\nradius = 0.02\nheight = 0.12\nmaterial = "glass"\n',
                  text, flags=re.M)
    blocks = text.split("\n[[packing.contacts]]\n")
    kept = [blocks[0]] + [b for b in blocks[1:] if not re.search(r"^wall = ", b, re.M)]
    path = packing.replace(".toml", "_in_vessel.toml")
    open(path, "w").write("\n[[packing.contacts]]\n".join(kept))
    return path


def interior_coordination(packing, diameter, radius=0.02):
    """Contacts between grains per grain, over the grains whose centres lie more than 2 d
    from the side and 1 d above the floor: the bed away from the walls."""
    scene = tomllib.load(open(packing, "rb"))
    inner = {i for i, q in enumerate(scene["particle"])
             if radius - (q["position"][0] ** 2 + q["position"][1] ** 2) ** 0.5 > 2 * diameter
             and q["position"][2] > diameter}
    ends = [c["particles"] for c in scene["packing"].get("contacts", []) if "particles" in c]
    return sum((a in inner) + (b in inner) for a, b in ends) / max(1, len(inner))


def run_case(cdem, out, name, walls, seed):
    folder = os.path.join(out, f"{name}_seed{seed}")
    os.makedirs(folder, exist_ok=True)
    done = os.path.join(folder, "case.json")  # a case finished is not run again
    if os.path.exists(done):
        row = json.load(open(done))
        if "interior_coordination" not in row:  # a case from before the column was added
            d = json.load(open(os.path.join(folder, "analysis", "analysis.json")))["summary"]["mean_diameter_m"]
            row["interior_coordination"] = interior_coordination(os.path.join(folder, "packing.toml"), d)
        return row
    scene = os.path.join(folder, "scene.toml")
    base = open(os.path.join(ROOT, "data", "scenes", "first_scene.toml")).read()
    open(scene, "w").write(scene_text(base, walls, seed, folder))
    subprocess.run([cdem, "run", scene, "--quiet", "--overwrite"], check=True, stdout=subprocess.DEVNULL)
    def analyze(packing, into):
        subprocess.run([cdem, "analyze", packing, "--out", os.path.join(folder, into), "--no-plots"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return json.load(open(os.path.join(folder, into, "analysis.json")))["summary"]
    packing = os.path.join(folder, "packing.toml")
    s = analyze(packing, "analysis")
    v = analyze(analysis_scene(packing), "analysis_in_vessel") if walls else s
    r = json.load(open(os.path.join(folder, "report.json")))
    row = {"vessel": name, "seed": seed, "core_solid_fraction": s["core_solid_fraction"],
           "core_error": s["core_standard_error"], "core_in_vessel": v["core_solid_fraction"],
           "overall_solid_fraction": s["overall_solid_fraction"], "coordination": s["mean_coordination"],
           "wall_contacts_per_particle": s["wall_contacts_per_particle"],
           "interior_coordination": interior_coordination(packing, s["mean_diameter_m"]),
           "settled_at_s": r.get("settled_at_s", ""),
           "run_cpu_s": r["run_cpu_s"], "steps": r["steps"]}
    json.dump(row, open(done, "w"))
    return row


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cdem", default=os.path.join(ROOT, "build", "release", "app", "cdem"))
    p.add_argument("--out", default=os.path.join(ROOT, "out", "mesh_walls_study"))
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--jobs", type=int, default=2)
    o = p.parse_args()
    out = os.path.abspath(o.out)
    os.makedirs(out, exist_ok=True)
    cases = [(name, walls, seed) for name, walls in vessels(out) for seed in o.seeds]
    with concurrent.futures.ThreadPoolExecutor(o.jobs) as pool:
        rows = list(pool.map(lambda c: run_case(o.cdem, out, *c), cases))
    with open(os.path.join(out, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = ["| vessel | core solid fraction | in the analytic vessel | coordination | away from the walls | "
             "wall contacts per particle | CPU s per 1000 steps |", "|---|---|---|---|---|---|---|"]
    for name in dict.fromkeys(r["vessel"] for r in rows):
        mine = [r for r in rows if r["vessel"] == name]
        phi = [r["core_solid_fraction"] for r in mine]
        phi_v = [r["core_in_vessel"] for r in mine]
        z = [r["coordination"] for r in mine]
        zi = [r["interior_coordination"] for r in mine]
        zw = [r["wall_contacts_per_particle"] for r in mine]
        cost = [1000 * r["run_cpu_s"] / r["steps"] for r in mine]
        sd = lambda v: statistics.stdev(v) if len(v) > 1 else 0.0
        lines.append(f"| {name} | {statistics.mean(phi):.4f} ± {sd(phi):.4f} | {statistics.mean(phi_v):.4f} ± "
                     f"{sd(phi_v):.4f} | {statistics.mean(z):.3f} ± {sd(z):.3f} | {statistics.mean(zi):.3f} ± {sd(zi):.3f} | "
                     f"{statistics.mean(zw):.3f} ± "
                     f"{sd(zw):.3f} | {statistics.mean(cost):.3f} |")
    open(os.path.join(out, "summary.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
