#!/usr/bin/python3
"""The README's current numbers, from one run: cdem and each peer code on the same scenes, one
after the other, one thread each (the two-process row: two), then the table.

Usage, from the project root, on a machine that is otherwise idle:

    /usr/bin/python3 bench/current.py                   # everything, about 45 min
    /usr/bin/python3 bench/current.py --only demo,bullet  # some parts; the others' files stay
    /usr/bin/python3 bench/current.py --table           # the table from the files already there

The parts:

- spheres: `cdem bench` pours data/scenes/bench/spheres_10k.toml to rest, then LIGGGHTS runs
  the same scene for its whole 0.8 s (`bench/peers/run.sh full`);
- beds: cdem pours cubes_2k and tetra_2k, and YADE and cdem step on from the same bed
  (`bench/peers/run.sh bed`);
- bullet: Bullet's rigid bodies and cdem on 1 and 2 processes pour bullet_cubes
  (`bench/peers/run.sh bullet --with-cdem`);
- demo: the default scene, as `make demo` runs it.

Every file goes to bench/results/current/ (--out), and the table to current.md there. The
peers are installed from Debian when missing (bench/peers/README.md).
"""
import argparse
import datetime
import glob
import json
import os
import resource
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PARTS = ["spheres", "beds", "bullet", "demo"]


def run(cmd, env=None):
    """Runs cmd from the project root; returns its wall and CPU seconds (the process and its
    children)."""
    print("+ " + " ".join(cmd), flush=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = datetime.datetime.now()
    subprocess.run(cmd, cwd=ROOT, env={**os.environ, **(env or {})}, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return (datetime.datetime.now() - t0).total_seconds(), cpu


def run_parts(parts, out, cdem):
    peers = str(ROOT / "bench/peers/run.sh")
    env = {"RESULTS_DIR": str(out), "CDEM": cdem}
    if "spheres" in parts:
        for old in glob.glob(str(out / "scenes-*.json")):
            os.remove(old)
        run([cdem, "bench", "data/scenes/bench/spheres_10k.toml", "--threads", "1", "--quiet", "--out", str(out)])
        run([peers, "full"], {**env, "THREADS": "1", "CODES": "liggghts"})
    if "beds" in parts:
        run([peers, "bed"], {**env, "THREADS": "1", "BED_DIR": str(ROOT / "out/current/beds")})
    if "bullet" in parts:
        run([peers, "bullet", "--with-cdem"], {**env, "BULLET_DIR": str(ROOT / "out/current/bullet")})
    if "demo" in parts:
        wall, cpu = run([cdem, "run", "data/scenes/demo.toml", "--out", "out/current/demo", "--overwrite",
                         "--quiet"])
        report = json.loads((ROOT / "out/current/demo/report.json").read_text())
        keep = {k: report[k] for k in ("status", "particles", "steps", "run_wall_s", "particle_steps_per_s")}
        keep.update(process_wall_s=wall, cpu_s=cpu, date=datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
                    command="cdem run data/scenes/demo.toml --out out/current/demo --overwrite --quiet")
        (out / "demo.json").write_text(json.dumps(keep, indent=1) + "\n")


def load(out, name):
    path = out / name
    return json.loads(path.read_text()) if path.exists() else None


def count(n):
    return f"{int(n):,}".replace(",", " ")


def sci(x):
    mantissa, exponent = f"{x:.2e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def table(out):
    """The README's table, from the files in `out`; a part not run is left out."""
    rows = ["| scene | cdem | peer | ratio |", "|---|---|---|---|"]
    dates = []
    scenes = sorted(glob.glob(str(out / "scenes-*.json")))
    liggghts = load(out, "peers-liggghts-spheres_10k-1t.json")
    if scenes and liggghts:
        c = json.loads(Path(scenes[-1]).read_text())["runs"][0]
        rows.append(f"| 10 000 spheres poured to rest, 1 thread (`spheres_10k`) | {sci(c['particle_steps_per_s'])} "
                    f"particle-steps/s ({count(c['steps'])} steps to rest) | LIGGGHTS {liggghts['version']}: "
                    f"{sci(liggghts['particle_steps_per_s'])} | {c['particle_steps_per_s'] / liggghts['particle_steps_per_s']:.2f} |")
        dates.append(liggghts["date"])
    for scene, what in (("cubes_2k", "2 000 cubes"), ("tetra_2k", "2 000 tetrahedra")):
        c, y = load(out, f"bed-cdem-{scene}-1t.json"), load(out, f"bed-yade-{scene}-1t.json")
        if c and y:
            rows.append(f"| {what} from one bed at rest, 1 thread (`{scene}`) | {sci(c['particle_steps_per_s'])} "
                        f"particle-steps/s | YADE {y['version']} Polyhedra: {sci(y['particle_steps_per_s'])} | "
                        f"{c['particle_steps_per_s'] / y['particle_steps_per_s']:.0f} × |")
            dates.append(y["date"])
    b = load(out, "peers-bullet-bullet_cubes-1t.json")
    c1, c2 = load(out, "peers-cdem-bullet_cubes-1t.json"), load(out, "peers-cdem-bullet_cubes-2p.json")
    if b and c1:
        rows.append(f"| 2 000 cubes (2 mm, k_n = 1000 N/m, e = mu = 0.5) dropped into a cylinder, 1.0 s, 1 thread "
                    f"(`bullet_cubes`) | {c1['cpu_s']:.0f} s CPU ({count(c1['steps'])} steps), core solid fraction "
                    f"{c1['core_solid_fraction']:.3f} ± {c1['core_standard_error']:.3f} | Bullet {b['version'].split()[-1]} "
                    f"rigid bodies ({b['solver_iterations']} iterations, steps of {sci(b['time_step_s']).replace('.00', '')} s): {b['cpu_s']:.0f} s, "
                    f"{b['core_solid_fraction']:.3f} ± {b['core_standard_error']:.3f} | {c1['cpu_s'] / b['cpu_s']:.1f} × "
                    f"Bullet's CPU |")
        dates.append(c1["date"])
        if c2:
            one, two = ROOT / c1["checkpoint"], ROOT / c2["checkpoint"]
            same = "the same checkpoint, byte for byte" if one.exists() and two.exists() and \
                one.read_bytes() == two.read_bytes() else "checkpoints not compared"
            rows.append(f"| the same on 2 processes of 1 thread | {c2['wall_s']:.0f} s wall, {same} | "
                        f"1 process: {c1['wall_s']:.0f} s; Bullet: {b['wall_s']:.0f} s | {c1['wall_s'] / c2['wall_s']:.2f} × "
                        f"1 process; {c2['wall_s'] / b['wall_s']:.1f} × Bullet's wall |")
    d = load(out, "demo.json")
    if d:
        rows.append(f"| `make demo` (500 mixed grains, 1 thread) | {d['cpu_s']:.0f} s CPU, {count(d['steps'])} steps, "
                    f"{sci(d['particle_steps_per_s'])} particle-steps/s | — | — |")
        dates.append(d["date"])
    when = max(dates)[:10] if dates else "never"
    return "\n".join(rows) + f"\n\nMeasured {when} by `/usr/bin/python3 bench/current.py` on " \
        f"{machine()}, one part after the other; its files are in `bench/results/current/`. " \
        "Each rate and the 2-process wall time are one run, not medians of paired runs: " \
        "repeated runs of one binary have differed by up to 12 % here (`docs/performance.md`).\n"


def machine():
    cpu = "?"
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    return f"{cpu}, {os.cpu_count()} cores"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="comma-separated parts: " + ",".join(PARTS))
    ap.add_argument("--table", action="store_true", help="only print the table from the files there")
    ap.add_argument("--out", default=str(ROOT / "bench/results/current"), help="folder of the results")
    ap.add_argument("--cdem", default=os.environ.get("CDEM", str(ROOT / "build/release/app/cdem")))
    args = ap.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    parts = PARTS if not args.only else args.only.split(",")
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        sys.exit(f"bench/current.py: unknown part {unknown[0]!r} (valid: {', '.join(PARTS)})")
    if not args.table:
        run_parts(parts, out, str(Path(args.cdem).resolve()))
    text = table(out)
    (out / "current.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
