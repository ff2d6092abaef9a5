#!/usr/bin/python3
"""Speed against accuracy: what each cost knob of cdem buys.

For every setting that trades run time for accuracy this script runs small scenes at a
range of values, takes the cost from each run's report.json (wall seconds, particle-steps
per second) and measures the error against a reference that is computed, never assumed:
an analytic answer where one exists, otherwise the finest setting of the same sweep.

    /usr/bin/python3 docs/speed_accuracy/run.py                   # every sweep, ~20 min
    /usr/bin/python3 docs/speed_accuracy/run.py --only dt,skin    # some sweeps
    /usr/bin/python3 docs/speed_accuracy/run.py --quick           # smoke test, ~1 min
    /usr/bin/python3 docs/speed_accuracy/run.py --plot-only       # redraw from the CSV

Run it from the project root. The cdem binary comes from --cdem, else $CDEM, else
build/release/app/cdem. Generated scenes and run folders go to --work (default
out/speed_accuracy). Results: docs/speed_accuracy/results.csv, speed_accuracy.png and
recommended.md (the quick mode writes *_quick files instead, so that a smoke test never
overwrites the study). A sweep given with --only replaces its own rows in the CSV and
keeps the other sweeps' rows.

Sweeps (names for --only): dt, stiffness, stiffness_cubes, facets, contact, limits, skin;
README.md beside this script says what each measures.
"""
import argparse
import csv
import json
import math
import os
import random
import re
import shutil
import statistics
import subprocess
import sys
import time
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
SWEEPS = ["dt", "stiffness", "stiffness_cubes", "facets", "contact", "limits", "towers", "skin"]

# Acceptance bounds for the recommendation: the cheapest setting whose error is below the
# bound in every case of its sweep. The kind of error is the CSV's error_kind.
BOUNDS = {
    "dt": (0.01, "relative error of restitution (head-on) or of the rebound velocities "
                 "(oblique cubes), worst pair"),
    "stiffness": (0.005, "absolute deviation of the solid fraction from the stiffest run"),
    "stiffness_cubes": (0.005, "absolute deviation of the cubes' core solid fraction from the "
                               "stiffest run"),
    "facets": (1e-3, "deviation of the resting heights from the analytic shape, in d"),
    "contact": (0.5, "largest tilt in the suite's rest cases, degrees (and every case passed)"),
    "limits": (0.5, "cases of the near-limit suite failed (none); the default is the method that "
                    "fails fewest at t_c = 1e-4 s"),
    "towers": (0.5, "towers of the near-limit suite failed (none): every body within 1 % of its "
                    "size and at rest (kinetic energy below 1e-9 m g L) over the last 0.5 s of 2 s"),
    "skin": (1e-3, "largest position deviation from skin 0.1, in d"),
}
# The stiffness sweep also bounds the largest overlap (fraction of the particle size).
STIFFNESS_OVERLAP_BOUND = 0.02

COLUMNS = ["knob", "case", "setting", "status", "run_wall_s", "process_wall_s", "cpu_s",
           "particle_steps_per_s", "steps", "particles", "time_step_s",
           "largest_overlap_fraction", "settled_at_s", "us_per_contact", "error", "error_kind",
           "reference", "error2", "error2_kind", "cost_from", "note"]


# ----------------------------------------------------------------------------------------
# Scene files
# ----------------------------------------------------------------------------------------

def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"not a finite number: {v}")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v)} to TOML")


def toml_dump(scene):
    """Scene dict -> TOML text: dicts become [tables], lists of dicts [[arrays of tables]],
    dicts inside a table inline tables."""
    out = []
    for name, body in scene.items():
        blocks = body if isinstance(body, list) else [body]
        for block in blocks:
            out.append(f"[[{name}]]" if isinstance(body, list) else f"[{name}]")
            for k, v in block.items():
                out.append(f"{k} = {toml_value(v)}")
            out.append("")
    return "\n".join(out)


def materials(restitution=0.3, friction=0.4, collision_time=1e-4, walls=True, **law):
    """Glass grains (and steel walls): the materials and the laws of every pair."""
    mats = [{"name": "glass", "density": 2500.0}]
    pairs = [["glass", "glass"]]
    if walls:
        mats.append({"name": "steel", "density": 7800.0})
        pairs.append(["glass", "steel"])
    laws = [dict({"materials": p, "collision_time": collision_time, "restitution": restitution,
                  "friction": friction}, **law) for p in pairs]
    return {"material": mats, "interaction": laws}


def simulation(end_time, fraction=0.025, skin=None, max_overlap=None, gravity=-9.81):
    s = {"gravity": [0.0, 0.0, gravity], "time_step": "auto", "time_step_fraction": fraction,
         "end_time": end_time, "threads": 1}
    if skin is not None:
        s["skin_fraction"] = skin
    if max_overlap is not None:
        s["max_overlap_fraction"] = max_overlap
    return s


def quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw]


def quat_conj(q):
    return [q[0], -q[1], -q[2], -q[3]]


def rotate(q, v):
    """The vector v of the body frame in the world frame."""
    w = quat_mul(quat_mul(q, [0.0] + list(v)), quat_conj(q))
    return w[1:]


def axis_angle(axis, angle):
    n = math.sqrt(sum(x * x for x in axis))
    h = angle / 2
    return [math.cos(h)] + [math.sin(h) * x / n for x in axis]


def random_quat(rng):
    """Uniform random rotation (Shoemake's method)."""
    u1, u2, u3 = rng.random(), rng.random(), rng.random()
    a, b = math.sqrt(1 - u1), math.sqrt(u1)
    return [a * math.sin(2 * math.pi * u2), a * math.cos(2 * math.pi * u2),
            b * math.sin(2 * math.pi * u3), b * math.cos(2 * math.pi * u3)]


def d_sphere_equivalent(volume):
    return (6.0 * volume / math.pi) ** (1.0 / 3.0)


# ----------------------------------------------------------------------------------------
# Running cdem
# ----------------------------------------------------------------------------------------

class Runner:
    def __init__(self, cdem, work, threads, reuse=False):
        self.cdem = cdem
        self.work = work
        self.threads = threads
        self.reuse = reuse
        (work / "scenes").mkdir(parents=True, exist_ok=True)
        (work / "runs").mkdir(parents=True, exist_ok=True)

    def run(self, name, scene):
        """Writes the scene, runs it and returns its report.json (plus the process's wall
        time, the warnings on stderr and the exit code) and the final particles of
        packing.toml. A run that stops (exit 3) still leaves both; other failures raise."""
        path = self.work / "scenes" / f"{name}.toml"
        out = self.work / "runs" / name
        scene = dict(scene)
        scene["output"] = {"interval": 0.0, "directory": str(out)}
        text = f"# Generated by docs/speed_accuracy/run.py: {name}\n" + toml_dump(scene)
        done = out / "runner.json"
        if (self.reuse and path.exists() and path.read_text() == text and done.exists()
                and (out / "packing.toml").exists()):
            # The same scene already ran to the end (same binary is the caller's promise):
            # its report and the times measured then stand.
            report = json.loads((out / "report.json").read_text())
            report.update(json.loads(done.read_text()))
            with open(out / "packing.toml", "rb") as f:
                packing = tomllib.load(f)
            print(f"  {name}: reused, {report['steps']} steps", flush=True)
            return report, packing.get("particle", [])
        path.write_text(text)
        if out.exists():
            shutil.rmtree(out)
        cmd = [str(self.cdem), "run", str(path), "--out", str(out), "--quiet",
               "--threads", str(self.threads)]
        t0 = time.perf_counter()
        # Reaped with wait4 so that the run's own CPU time is known: on a shared machine
        # it varies less than the wall time. Output goes to files, not pipes, so that the
        # child never blocks on a full pipe while we wait.
        (self.work / "logs").mkdir(exist_ok=True)
        err_path = self.work / "logs" / f"{name}.stderr"
        with open(os.devnull, "wb") as dn, open(err_path, "wb") as ef:
            p = subprocess.Popen(cmd, stdout=dn, stderr=ef)
            _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        stderr = err_path.read_text()
        out.mkdir(parents=True, exist_ok=True)
        (out / "stderr.txt").write_text(stderr)
        if p.returncode not in (0, 3):
            raise RuntimeError(f"{name}: cdem exited with {p.returncode}:\n{stderr}")
        report = json.loads((out / "report.json").read_text())
        report["process_wall_s"] = wall
        report["cpu_s"] = usage.ru_utime + usage.ru_stime
        report["exit_code"] = p.returncode
        report["warnings"] = [ln.strip() for ln in stderr.splitlines()
                              if "warning" in ln.lower()]
        done.write_text(json.dumps({k: report[k] for k in
                                    ("process_wall_s", "cpu_s", "exit_code", "warnings")}))
        with open(out / "packing.toml", "rb") as f:
            packing = tomllib.load(f)
        print(f"  {name}: {report['status']}, {report['steps']} steps, "
              f"{report['run_wall_s']:.2f} s", flush=True)
        return report, packing["particle"] if "particle" in packing else []

    def analyze(self, name, samples, core=None, folder="analysis"):
        """Re-measures a run's packing with more sample points; returns analysis.json.
        core: the diameters left out at the bottom, wall and top (default: cdem's)."""
        out = self.work / "runs" / name
        cmd = [str(self.cdem), "analyze", str(out / "packing.toml"), "--out",
               str(out / folder), "--samples", str(samples), "--no-plots"]
        if core is not None:
            cmd += ["--bottom", str(core), "--wall", str(core), "--top", str(core)]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(f"{name}: cdem analyze exited with {p.returncode}:\n{p.stderr}")
        return json.loads((out / folder / "analysis.json").read_text())


def cost_row(knob, case, setting, report, **extra):
    row = {c: "" for c in COLUMNS}
    row.update(knob=knob, case=case, setting=setting, status=report.get("status", ""),
               run_wall_s=report.get("run_wall_s", ""),
               process_wall_s=round(report.get("process_wall_s", 0.0), 4),
               cpu_s=round(report["cpu_s"], 3) if "cpu_s" in report else "",
               particle_steps_per_s=report.get("particle_steps_per_s", ""),
               steps=report.get("steps", ""), particles=report.get("particles", ""),
               time_step_s=report.get("time_step_s", ""),
               largest_overlap_fraction=report.get("largest_overlap_fraction", ""),
               settled_at_s="" if report.get("settled_at_s") is None else report["settled_at_s"])
    notes = []
    if report.get("exit_code") == 3:
        notes.append("run stopped")
    notes += report.get("warnings", [])
    row["note"] = "; ".join(notes)
    row.update(extra)
    return row


# ----------------------------------------------------------------------------------------
# 1. Time step over collision time
# ----------------------------------------------------------------------------------------

T_C = 1e-4          # s, collision time of the impact scenes
E_TARGET = 0.5      # restitution of the impact scenes
V_REL = 0.2         # m/s, closing speed of each pair
PAIRS = 16


def impact_scene(case, fraction, rng_seed=11):
    """PAIRS independent pairs, one per row along y, closing along x at V_REL. The gaps
    spread the first touch over the phase of the coarsest step, so the worst pair shows
    the error of the worst phase."""
    friction = 0.4 if case == "cube_oblique" else 0.0
    scene = {"simulation": simulation(0.0, fraction, gravity=0.0)}
    scene.update(materials(restitution=E_TARGET, friction=friction, collision_time=T_C,
                           walls=False))
    a = 0.0035                         # cube edge; sphere radius below
    r = 0.002
    if case == "sphere_pair":
        scene["shape"] = [{"name": "g", "type": "sphere", "radius": r}]
    else:
        scene["shape"] = [{"name": "g", "type": "cuboid", "edges": [a, a, a]}]
    rng = random.Random(rng_seed)
    gap_span = 0.2 * T_C * V_REL       # the largest step's travel
    parts, longest = [], 0.0
    for i in range(PAIRS):
        gap = gap_span * (i + 0.5) / PAIRS
        y = 0.012 * i
        if case == "sphere_pair":
            qa = qb = [1.0, 0.0, 0.0, 0.0]
            ha = hb = r
            za = zb = 0.0
        elif case == "cube_face":
            qa = qb = [1.0, 0.0, 0.0, 0.0]
            ha = hb = a / 2
            za = zb = 0.0
        else:
            qa, qb = random_quat(rng), random_quat(rng)
            # Half extent along x of each rotated cube: no overlap at the start.
            ha = a / 2 * sum(abs(rotate(qa, e)[0]) for e in ([1, 0, 0], [0, 1, 0], [0, 0, 1]))
            hb = a / 2 * sum(abs(rotate(qb, e)[0]) for e in ([1, 0, 0], [0, 1, 0], [0, 0, 1]))
            za, zb = 0.0, (rng.random() - 0.5) * a   # off-centre by up to half an edge
        # The oblique pairs start up to (ha + hb - a) further apart than they touch.
        longest = max(longest, gap + (ha + hb - (2 * r if case == "sphere_pair" else a)))
        for x, z, q, v in ((-(ha + gap / 2), za, qa, V_REL / 2), (hb + gap / 2, zb, qb, -V_REL / 2)):
            parts.append({"shape": "g", "material": "glass", "position": [x, y, z],
                          "orientation": q, "velocity": [v, 0.0, 0.0]})
    scene["particle"] = parts
    # Time to close the largest gap, then ample time for the contact (and any second
    # touch of a spinning cube) to end.
    scene["simulation"]["end_time"] = longest / V_REL + 50 * T_C
    return scene


def sweep_dt(runner, quick):
    settings = [0.01, 0.05, 0.2] if quick else [0.005, 0.01, 0.02, 0.025, 0.05, 0.1, 0.2]
    finest = min(settings)
    rows = []
    for case in ("sphere_pair", "cube_face", "cube_oblique"):
        results = {}
        for f in settings:
            results[f] = runner.run(f"dt_{case}_{f:g}", impact_scene(case, f))
        ref_parts = results[finest][1]
        for f in settings:
            report, parts = results[f]
            if case in ("sphere_pair", "cube_face"):
                errs = []
                for i in range(PAIRS):
                    va, vb = parts[2 * i]["velocity"][0], parts[2 * i + 1]["velocity"][0]
                    e = (vb - va) / V_REL
                    errs.append(abs(e - E_TARGET) / E_TARGET)
                err, kind, ref = max(errs), "|e - e0|/e0, worst of 16 pairs", f"analytic e = {E_TARGET}"
                err2, kind2 = sum(errs) / len(errs), "mean over pairs"
            else:
                a = 0.0035
                errs = []
                for p, q in zip(parts, ref_parts):
                    dv = math.dist(p["velocity"], q["velocity"])
                    dw = math.dist(p["angular_velocity"], q["angular_velocity"]) * a / 2
                    errs.append((dv + dw) / V_REL)
                err = max(errs) if f != finest else 0.0
                kind = "(|dv| + |dw| a/2)/v_rel after impact, worst particle"
                ref = f"finest fraction {finest:g}"
                err2, kind2 = (sum(errs) / len(errs) if f != finest else 0.0), "mean over particles"
            if report.get("exit_code") == 3:
                err = float("nan")
            rows.append(cost_row("dt", case, f"{f:g}", report, error=f"{err:.6g}",
                                 error_kind=kind, reference=ref, error2=f"{err2:.6g}",
                                 error2_kind=kind2, cost_from="same run"))
    return rows


# ----------------------------------------------------------------------------------------
# 2. Stiffness (collision time) in a pour with a core
# ----------------------------------------------------------------------------------------

def core_pour_scene(collision_time, quick, seed=3):
    """data/scenes/tests/core_pour.toml: 400 glass spheres (d = 4 mm) in a vessel 8 d
    wide, in two batches; the bed is about 7 d deep, so it has a core. The safety stop on
    overlaps is lifted to 0.5 so that the soft end of the sweep is measured, not stopped.
    The quick version pours 120 spheres (no core: the overall solid fraction is used)."""
    scene = pour_scene(quick, materials(collision_time=collision_time, rolling_friction=0.05),
                       {"name": "ball", "type": "sphere", "radius": 0.002},
                       {"radius": 0.016, "height": 0.1, "material": "steel"},
                       {"count": 400, "region": {"radius": 0.015, "z_min": 0.03, "z_max": 0.09},
                        "batches": 2, "seed": seed},
                       {"count": 120, "region": {"radius": 0.015, "z_min": 0.005, "z_max": 0.04}})
    return scene


def pour_scene(quick, laws, shape, vessel, insertion, quick_insertion):
    """A pour of one shape of glass in batches 0.05 s apart, run until settled (at most
    1.5 s; the quick version 0.6 s, one batch, `quick_insertion`'s count and region)."""
    scene = {"simulation": simulation(0.6 if quick else 1.5, 0.05, max_overlap=0.5),
             "settle": {"energy_ratio": 1e-4, "speed_ratio": 0.02, "min_time": 0.1 if quick else 0.2}}
    scene.update(laws)
    scene["shape"] = [shape]
    scene["vessel"] = vessel
    ins = {"shapes": shape["name"], "material": "glass", "mode": "batches", "interval": 0.05}
    ins.update(insertion)
    if quick:
        ins.update(quick_insertion, batches=1)
    scene["insertion"] = [ins]
    return scene


CUBE_EDGE = 0.0032        # m; the sphere of the same volume has d = 1.241 a = 3.97 mm


def cube_pour_scene(collision_time, quick, seed=3, coherence=True):
    """The cube twin of core_pour: 300 glass cubes (edge 3.2 mm, d_eq = 3.97 mm) poured in
    three batches into a vessel 7 d_eq wide; the bed is about 8.5 d_eq deep, so the default
    core (2 d left out at the bottom, wall and top) is about 3 d wide and 4 d tall. The
    same laws as core_pour but no rolling friction: a cube does not roll, so it needs none
    to come to rest. coherence = False gives GJK every step, the code before contact
    coherence. The quick version pours 100 cubes (no core)."""
    scene = pour_scene(quick, materials(collision_time=collision_time),
                       {"name": "cube", "type": "cuboid", "edges": [CUBE_EDGE] * 3},
                       {"radius": 0.014, "height": 0.12, "material": "steel"},
                       {"count": 300, "region": {"radius": 0.011, "z_min": 0.02, "z_max": 0.1},
                        "batches": 3, "seed": seed},
                       {"count": 100, "region": {"radius": 0.011, "z_min": 0.005, "z_max": 0.1}})
    scene["contact"] = {"coherence": coherence}
    return scene


def solid_fraction(analysis):
    """The core solid fraction of an analysis.json, or the overall one without a core."""
    summary = analysis["summary"]
    if summary.get("core_solid_fraction") is not None:
        return summary["core_solid_fraction"], "core"
    return summary["overall_solid_fraction"], "overall"


def sweep_stiffness(runner, quick, samples):
    settings = [1e-4, 3e-4, 1e-3] if quick else [1e-5, 3e-5, 1e-4, 3e-4, 1e-3]
    stiffest = min(settings)
    floor_setting = 1e-4
    floor_seeds = [] if quick else [4, 5]
    runs = {}
    for tc in settings:
        name = f"stiffness_{tc:g}"
        runs[tc] = runner.run(name, core_pour_scene(tc, quick)) + (runner.analyze(name, samples),)
    ref_phi, ref_kind = solid_fraction(runs[stiffest][2])
    rows = []
    for tc in settings:
        report, _, analysis = runs[tc]
        phi, kind = solid_fraction(analysis)
        ref = ref_phi
        if kind != ref_kind:   # compare like with like
            phi = analysis["summary"]["overall_solid_fraction"]
            ref = runs[stiffest][2]["summary"]["overall_solid_fraction"]
            kind = "overall"
        rows.append(cost_row("stiffness", "core_pour", f"{tc:g}", report,
                             error=f"{abs(phi - ref):.6g}",
                             error_kind=f"|phi - phi_ref|, {kind} solid fraction ({samples} points)",
                             reference=f"stiffest run, collision_time {stiffest:g} s "
                                       f"(phi = {ref:.4f})",
                             error2=report.get("largest_overlap_fraction", ""),
                             error2_kind="largest overlap / particle size",
                             cost_from="same run", note=f"phi = {phi:.5f}"))
    # The noise floor: the same setting, other insertion seeds. Chaos makes every pour a
    # different random packing, so a deviation below this spread is not resolved.
    if floor_seeds:
        phis = [solid_fraction(runs[floor_setting][2])[0]]
        for s in floor_seeds:
            name = f"stiffness_{floor_setting:g}_seed{s}"
            rep, _ = runner.run(name, core_pour_scene(floor_setting, quick, seed=s))
            phis.append(solid_fraction(runner.analyze(name, samples))[0])
            rows.append(cost_row("stiffness", "seed_floor", f"{floor_setting:g} seed {s}", rep,
                                 error=f"{abs(phis[-1] - phis[0]):.6g}",
                                 error_kind="|phi - phi(seed 3)| at the same collision time",
                                 reference=f"collision_time {floor_setting:g} s, seed 3",
                                 error2=rep.get("largest_overlap_fraction", ""),
                                 error2_kind="largest overlap / particle size",
                                 cost_from="same run", note=f"phi = {phis[-1]:.5f}"))
        mean = sum(phis) / len(phis)
        sd = math.sqrt(sum((p - mean) ** 2 for p in phis) / (len(phis) - 1))
        print(f"  seed-to-seed standard deviation of phi: {sd:.4f}")
    return rows


CUBE_SEED = 3               # the seed of the main series, coherent and GJK alike
CUBE_FLOOR_SEEDS = [4, 5, 6]     # more seeds of the coherent pour at every setting
CUBE_GJK_SEEDS = [4]             # and of the GJK pour, for a second paired cost


def sweep_stiffness_cubes(runner, quick, samples, jobs):
    """The stiffness sweep on cubes, with contact coherence (case cube_pour, the default)
    and without it (cube_pour_gjk: GJK every step, the narrow phase before coherence),
    so that the cost of a converged packing is charted before and after. The reference is
    the coherent pour of seed 3 at the stiffest setting. Every coherent setting is also
    poured with CUBE_FLOOR_SEEDS (rows seed_floor), which measure the seed-to-seed spread
    at that stiffness. The GJK pours use seed 3 and CUBE_GJK_SEEDS (rows gjk_seed_floor):
    their costs pair with the coherent runs' of the same seeds, while their packings
    differ by chaos, so their deviations are more samples of the spread, not a change the
    coherence made. Runs go `jobs` at a time, longest first."""
    from concurrent.futures import ThreadPoolExecutor
    settings = [3e-4, 1e-3] if quick else [3e-5, 1e-4, 3e-4, 1e-3]
    gjk_settings = [1e-3] if quick else [3e-5, 1e-4, 3e-4, 1e-3]
    stiffest = min(settings)
    floor = {tc: ([] if quick else CUBE_FLOOR_SEEDS) for tc in settings}
    gjk_floor = {tc: ([] if quick else CUBE_GJK_SEEDS) for tc in gjk_settings}
    todo = []   # (name, t_c, seed, coherence)
    for tc in settings:
        todo.append((f"cubes_{tc:g}", tc, CUBE_SEED, True))
        if tc in gjk_settings:
            todo.append((f"cubes_gjk_{tc:g}", tc, CUBE_SEED, False))
        todo += [(f"cubes_{tc:g}_seed{s}", tc, s, True) for s in floor[tc]]
        todo += [(f"cubes_gjk_{tc:g}_seed{s}", tc, s, False) for s in gjk_floor.get(tc, [])]
    # Cost goes as 1/t_c, GJK about 2.5 times coherence's: the longest start first so that
    # two slots finish together.
    todo.sort(key=lambda t: -(1.0 if t[3] else 2.5) / t[1])

    def one(job):
        name, tc, seed, coherence = job
        report, _ = runner.run(name, cube_pour_scene(tc, quick, seed, coherence))
        analysis = runner.analyze(name, samples)
        # The same bed with 1 d left out instead of 2: a core of 3 times the volume, as a
        # check on whether the smaller core's sampling of few grains sets the spread.
        wide = runner.analyze(name, samples, core=1, folder="analysis_core1")
        return report, analysis, wide

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        done = dict(zip((t[0] for t in todo), pool.map(one, todo)))
    for name, (_, analysis, _) in done.items():
        if not quick and not analysis["summary"].get("core", {}).get("measured"):
            raise RuntimeError(f"{name}: the bed has no core; the sweep needs one")

    def phis(name):
        _, a, w = done[name]
        phi, kind = solid_fraction(a)
        return phi, kind, solid_fraction(w)[0]

    ref_name = f"cubes_{stiffest:g}"
    ref, ref_kind, ref_wide = phis(ref_name)
    kind_txt = (f"|phi - phi_ref|, {ref_kind} solid fraction, 2 d left out ({samples} points)")
    rows = []

    def note(name, phi, wide):
        return (f"phi = {phi:.5f}; seed {name.split('seed')[-1] if 'seed' in name else CUBE_SEED}"
                f"; |phi - phi_ref| = {abs(phi - ref):.5f}; 1 d core phi = {wide:.5f} "
                f"(ref {ref_wide:.5f})")

    for case, prefix, ts in (("cube_pour", "cubes_", settings),
                             ("cube_pour_gjk", "cubes_gjk_", gjk_settings)):
        for tc in ts:
            name = f"{prefix}{tc:g}"
            phi, kind, wide = phis(name)
            report = done[name][0]
            rows.append(cost_row("stiffness_cubes", case, f"{tc:g}", report,
                                 error=f"{abs(phi - ref):.6g}", error_kind=kind_txt,
                                 reference=f"coherent pour, seed {CUBE_SEED}, collision_time "
                                           f"{stiffest:g} s (phi = {ref:.4f})",
                                 error2=report.get("largest_overlap_fraction", ""),
                                 error2_kind="largest overlap / particle size",
                                 cost_from="same run", note=note(name, phi, wide)))
    for case, prefix, seeds in (("seed_floor", "cubes_", floor),
                                ("gjk_seed_floor", "cubes_gjk_", gjk_floor)):
        for tc in settings:
            if not seeds.get(tc):
                continue
            base = phis(f"{prefix}{tc:g}")[0]
            for s in seeds[tc]:
                name = f"{prefix}{tc:g}_seed{s}"
                phi, kind, wide = phis(name)
                report = done[name][0]
                rows.append(cost_row("stiffness_cubes", case, f"{tc:g} seed {s}", report,
                                     error=f"{abs(phi - base):.6g}",
                                     error_kind=f"|phi - phi(seed {CUBE_SEED})| at the same "
                                                f"collision time, "
                                                f"{'coherent' if case == 'seed_floor' else 'GJK'}",
                                     reference=f"collision_time {tc:g} s, seed {CUBE_SEED}",
                                     error2=report.get("largest_overlap_fraction", ""),
                                     error2_kind="largest overlap / particle size",
                                     cost_from="same run", note=note(name, phi, wide)))
    return rows


# ----------------------------------------------------------------------------------------
# 3. Hull resolution of cylinders and ellipsoids
# ----------------------------------------------------------------------------------------

# A cylinder shorter than sqrt(3) times its radius has its axis as the largest principal
# moment, so the axis is the body's z both for the analytic shape and for its polyhedral
# version, whose frame is ordered by moment (smallest first).
CYL = {"diameter": 0.004, "length": 0.003}
ELL = {"semi_axes": [0.002, 0.0017, 0.001]}
D_CYL = d_sphere_equivalent(math.pi * (CYL["diameter"] / 2) ** 2 * CYL["length"])
D_ELL = d_sphere_equivalent(4 / 3 * math.pi * math.prod(ELL["semi_axes"]))


def shape_def(kind, facets):
    s = {"name": "g", "type": kind}
    s.update(CYL if kind == "cylinder" else ELL)
    if facets:
        s["facets"] = facets
    return s


def rest_scene(kind, facets, quick):
    """Bodies coming to rest, their resting heights being the measure (closed forms for
    the analytic shape in brackets):
    cylinder: one lying on its side on the floor (axis at R), and one lying in the groove
    of two held cylinders side by side (R sqrt 3 above their axes);
    ellipsoid: one on the floor on its shortest axis (c), and one on the pole of a held
    ellipsoid (2 c above its centre).
    The held bodies keep the configurations determinate: a free pyramid of cylinders
    jams in many ways by friction, and two free ellipsoids stacked pole on pole rock
    themselves over. With a collision time of 2e-4 s the weight's overlaps are ~1e-5 d.
    Returns the scene and the closed-form heights of the free bodies (None for held)."""
    scene = {"simulation": simulation(0.1 if quick else 0.4, 0.025)}
    # Cundall's local damping stops the rolling and rocking that contact damping leaves
    # alone (a body rolling without slip does not work the dashpot); it does not change
    # where a body comes to rest.
    scene["simulation"]["local_damping"] = 0.5
    # Ends once every body is at rest to ~1e-5 d (speeds below 2e-5 sqrt(g d), a few
    # um/s), so that the expensive fine hulls do not run longer than they need.
    scene["settle"] = {"energy_ratio": 1e-9, "speed_ratio": 2e-5, "min_time": 0.05}
    # Friction 1 lets a faceted body stop on the first faces it reaches instead of
    # creeping down facets near the friction angle.
    scene.update(materials(collision_time=2e-4, restitution=0.3, friction=1.0, walls=False))
    scene["shape"] = [shape_def(kind, facets)]
    scene["plane"] = [{"normal": [0.0, 0.0, 1.0], "point": [0.0, 0.0, 0.0], "material": "glass"}]
    g = 2e-6        # starting gaps (m)
    lift = 0.001    # the held bodies float this far above the floor
    # Each body starts turned about its symmetry axis by a seeded random angle, the same
    # for every setting: placed exactly symmetric, a prism would balance on an edge.
    rng = random.Random(21)
    parts = []

    def add(x, z, q, fixed=False):
        p = {"shape": "g", "material": "glass", "position": [x, 0.0, z], "orientation": q}
        if fixed:
            p["fixed"] = True
        parts.append(p)

    if kind == "cylinder":
        R = CYL["diameter"] / 2

        def turned():     # lying along y, rolled by a random angle about its axis
            return quat_mul(axis_angle([0.0, 1.0, 0.0], 2 * math.pi * rng.random()),
                            axis_angle([1.0, 0.0, 0.0], math.pi / 2))
        add(0.0, R + g, turned())
        zb = R + lift
        add(0.02 - R - g, zb, turned(), fixed=True)
        add(0.02 + R + g, zb, turned(), fixed=True)
        add(0.02, zb + math.sqrt(3) * R + 3 * g, turned())
        closed = [R, None, None, zb + math.sqrt(3) * R]
    else:
        # Ellipsoids are also tipped by 1 degree about a random horizontal axis, as a
        # faceted one balances on its pole vertex otherwise (the held one stays upright);
        # each starts just above what is below it (its support along -z).
        c = ELL["semi_axes"][2]

        def turned(tip):
            phi = 2 * math.pi * rng.random()
            q = quat_mul(axis_angle([math.cos(phi), math.sin(phi), 0.0], math.radians(tip)),
                         axis_angle([0.0, 0.0, 1.0], 2 * math.pi * rng.random()))
            n = rotate(quat_conj(q), [0.0, 0.0, 1.0])      # the vertical in the body frame
            return q, math.sqrt(sum((ai * ni) ** 2 for ai, ni in zip(ELL["semi_axes"], n)))
        q, h = turned(1.0)
        add(0.0, h + g, q)
        zb = c + lift
        q, _ = turned(0.0)
        add(0.02, zb, q, fixed=True)
        q, h = turned(1.0)
        add(0.02, zb + c + h + g, q)
        closed = [c, None, zb + 2 * c]
    scene["particle"] = parts
    return scene, closed


BED_STEPS = 500     # steps of each bed run that times a hull


def facet_bed_scene(kind, quick):
    """40 grains of the analytic shape poured into a narrow cylinder until settled: the
    bed on which every hull resolution is timed."""
    scene = {"simulation": simulation(0.15 if quick else 0.4, 0.025),
             "settle": {"energy_ratio": 1e-4, "speed_ratio": 0.02, "min_time": 0.1}}
    scene.update(materials())
    scene["shape"] = [shape_def(kind, 0)]
    scene["vessel"] = {"radius": 0.012, "height": 0.08, "material": "steel"}
    # The region is 6 cm tall: 3 cm held only 38 of the 40 cylinders without overlap.
    scene["insertion"] = [{"count": 20 if quick else 40, "shapes": "g", "material": "glass",
                           "region": {"radius": 0.0105, "z_min": 0.001, "z_max": 0.06},
                           "seed": 5}]
    return scene


def bed_cost_scene(bed_packing, kind, facets, quick):
    """The settled bed continued for BED_STEPS steps with the shape replaced by its
    polyhedral version (inscribed, so nothing starts deeper than in the bed). Its
    contacts start afresh, as the shape changed; the time step (t_c / 40) does not."""
    scene = {k: v for k, v in bed_packing.items() if k != "packing"}
    scene["simulation"] = dict(scene["simulation"])
    steps = BED_STEPS // 2 if quick else BED_STEPS
    scene["simulation"].update(end_time=steps * 0.025 * 1e-4, threads=1)
    scene.pop("settle", None)
    scene["shape"] = [shape_def(kind, facets)]
    return scene


def axis_of(p):
    """World direction of the body's z axis (the cylinder's axis, the ellipsoid's c)."""
    return rotate(p["orientation"], [0.0, 0.0, 1.0])


def elevation(p):
    """Angle (deg) of the body's symmetry axis above the horizontal."""
    return math.degrees(math.asin(min(1.0, abs(axis_of(p)[2]))))


def sweep_facets(runner, quick):
    """Resting heights of cylinders and ellipsoids against the analytic shape; the cost
    of each hull timed on a settled bed (the rest scenes have too few contacts)."""
    settings = [0, 8, 32] if quick else [0, 8, 16, 32, 64, 128]
    rows = []
    for kind, d in (("cylinder", D_CYL), ("ellipsoid", D_ELL)):
        runner.run(f"facets_bed_{kind}", facet_bed_scene(kind, quick))
        with open(runner.work / "runs" / f"facets_bed_{kind}" / "packing.toml", "rb") as f:
            bed = tomllib.load(f)
        rest, cost = {}, {}
        for n in settings:
            scene, closed = rest_scene(kind, n, quick)
            rest[n] = runner.run(f"facets_rest_{kind}_{n}", scene)
            cost[n] = runner.run(f"facets_cost_{kind}_{n}", bed_cost_scene(bed, kind, n, quick))
        ref = rest[0][1]
        check = max(abs(p["position"][2] - h) for p, h in zip(ref, closed)
                    if h is not None) / d
        print(f"  {kind}: analytic run against the closed-form heights: {check:.2e} d")
        for n in settings:
            parts = rest[n][1]
            dz = max(abs(p["position"][2] - q["position"][2]) for p, q in zip(parts, ref)) / d
            # Tilt: the change of the symmetry axis's elevation (yaw in the plane is free).
            tilt = max(abs(elevation(p) - elevation(q)) for p, q in zip(parts, ref))
            if rest[n][0]["exit_code"] == 3 or rest[0][0]["exit_code"] == 3:
                dz = float("nan")     # a stopped rest run measures nothing
            report = cost[n][0]
            rows.append(cost_row(
                "facets", kind, str(n), report, error=f"{dz:.6g}",
                error_kind="largest |z - z_ref| / d of the resting bodies",
                reference=f"facets = 0 (analytic shape); it matches the closed-form heights "
                          f"to {check:.1e} d",
                error2=f"{tilt:.4g}",
                error2_kind="largest change of an axis's tilt against facets 0 (deg)",
                cost_from=f"{report['steps']} steps of a settled bed of "
                          f"{report['particles']} grains",
                note="; ".join(filter(None, [
                    cost_row("", "", "", report)["note"],
                    f"rest run {rest[n][0]['status']} at {rest[n][0]['time_s']:g} s, "
                    f"{rest[n][0]['particle_steps_per_s']:.3g} particle-steps/s, hull "
                    f"setup {rest[n][0]['setup_wall_s']:.3g} s"]))))
    return rows


# ----------------------------------------------------------------------------------------
# 5. Contact-point method: the stability suite
# ----------------------------------------------------------------------------------------

def sweep_contact(runner, quick, scenes_dir, given_csv):
    """cdem stability runs each case of the suite with every method and writes a CSV. The
    quick mode runs the suite's scenes with end times cut tenfold: the plumbing is
    exercised, but the pass/fail verdicts of a cut run mean nothing."""
    if given_csv:
        path = Path(given_csv)
        source = f"existing CSV {path.name}"
    else:
        out = runner.work / "runs" / "stability"
        if out.exists():
            shutil.rmtree(out)
        out.mkdir(parents=True)
        src = Path(scenes_dir)
        if quick:
            cut = runner.work / "scenes" / "stability_quick"
            if cut.exists():
                shutil.rmtree(cut)
            cut.mkdir(parents=True)
            for f in src.glob("*.toml"):
                text = re.sub(r"(?m)^(end_time\s*=\s*)([0-9.eE+-]+)",
                              lambda m: f"{m.group(1)}{float(m.group(2)) / 10:g}", f.read_text())
                (cut / f.name).write_text(text)
            src = cut
        t0 = time.perf_counter()
        p = subprocess.run([str(runner.cdem), "stability", "--suite", "comfortable", "--scenes", str(src),
                            "--out", str(out)],
                           capture_output=True, text=True)
        (out / "stderr.txt").write_text(p.stderr)
        print(f"  stability suite: exit {p.returncode}, {time.perf_counter() - t0:.1f} s", flush=True)
        if p.returncode not in (0, 3) or not (out / "stability.csv").exists():
            raise RuntimeError(f"cdem stability exited with {p.returncode}:\n{p.stderr}")
        path = out / "stability.csv"
        source = "cdem stability" + (" (quick: end times / 10, verdicts meaningless)" if quick else "")
    rows_in = list(csv.DictReader(open(path)))
    methods = list(dict.fromkeys(r["method"] for r in rows_in))
    rows = []
    for m in methods:
        rs = [r for r in rows_in if r["method"] == m]
        rest = [r for r in rs if r["outcome"] == "stand"]
        tilt = max(float(r["tilt_deg"]) for r in rest)
        drift = max(float(r["drift"]) for r in rest)
        failed = [r["case"] for r in rs if r["passed"] != "1"]
        row = {c: "" for c in COLUMNS}
        row.update(
            knob="contact", case="stability_suite", setting=m,
            status="all passed" if not failed else f"{len(failed)} of {len(rs)} failed",
            run_wall_s=f"{sum(float(r['wall_s']) for r in rs):.4g}",
            us_per_contact=f"{sum(float(r['us_per_contact']) for r in rs) / len(rs):.4g}",
            largest_overlap_fraction=f"{max(float(r['largest_overlap']) for r in rs):.4g}",
            error=f"{tilt:.6g}", error_kind="largest tilt over the rest cases (deg)",
            reference="statics: a body at rest does not tilt (0 deg)",
            error2=f"{drift:.6g}", error2_kind="largest drift over the rest cases / size",
            cost_from=f"{source}; cost = mean narrow phase + walls per contact per step",
            note=("failed: " + " ".join(failed)) if failed else "")
        rows.append(row)
    return rows


# ----------------------------------------------------------------------------------------
# 5b. Contact-point method near the limits of statics
# ----------------------------------------------------------------------------------------

LIMITS_DEFAULT_TC = 1e-4   # s: the stiffness at which the default is chosen


def sweep_limits(runner, quick, given_csv, jobs):
    """cdem stability --suite limits runs the near-limit suite (tipping, sliding, overhang,
    feature changes, energy) with every method at three collision times and writes a CSV; one
    row here per method and collision time: the cases failed, and the cost per contact. The
    quick mode runs the witness and the default at 5e-4 s only."""
    if given_csv:
        path = Path(given_csv)
        source = f"existing CSV {path.name}"
    else:
        out = runner.work / "runs" / "limits"
        if out.exists():
            shutil.rmtree(out)
        out.mkdir(parents=True)
        cmd = [str(runner.cdem), "stability", "--suite", "limits", "--out", str(out), "--jobs", str(jobs)]
        if quick:
            cmd += ["--collision-times", "5e-4", "--methods", "crowned,epa"]
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        (out / "stderr.txt").write_text(p.stderr)
        print(f"  near-limit suite: exit {p.returncode}, {time.perf_counter() - t0:.1f} s", flush=True)
        if p.returncode != 0 or not (out / "limits.csv").exists():
            raise RuntimeError(f"cdem stability exited with {p.returncode}:\n{p.stderr}")
        path = out / "limits.csv"
        source = "cdem stability --suite limits" + (" (quick)" if quick else "")
    # The hard landings are charted beside the suite, not counted in it; the towers have a
    # panel of their own.
    rows_all = [r for r in csv.DictReader(open(path)) if r["family"] != "impact"]
    rows = []
    for knob, rows_in in (("limits", [r for r in rows_all if r["family"] != "tower"]),
                          ("towers", [r for r in rows_all if r["family"] == "tower"])):
        rows += limit_rows(knob, rows_in, source)
    return rows


def limit_rows(knob, rows_in, source):
    """One row per method and collision time of a part of the near-limit suite: the cases
    failed, and the cost per contact."""
    rows = []
    for tc in dict.fromkeys(r["collision_time"] for r in rows_in):
        for m in dict.fromkeys(r["method"] for r in rows_in):
            rs = [r for r in rows_in if r["method"] == m and r["collision_time"] == tc]
            if not rs:
                continue
            failed = [r["case"] for r in rs if r["passed"] != "1"]
            row = {c: "" for c in COLUMNS}
            row.update(
                knob=knob, case=f"t_c {float(tc):g} s", setting=m,
                status="all passed" if not failed else f"{len(failed)} of {len(rs)} failed",
                run_wall_s=f"{sum(float(r['wall_s']) for r in rs):.4g}",
                steps=str(sum(int(r["steps"]) for r in rs)),
                us_per_contact=f"{statistics.median(float(r['us_per_contact']) for r in rs):.4g}",
                error=str(len(failed)), error_kind=f"cases failed of {len(rs)}",
                reference="rigid-body statics, Coulomb friction and energy conservation at each case's threshold",
                cost_from=f"{source}; cost = median over the cases of narrow phase + walls per contact per step",
                note=("failed: " + " ".join(failed)) if failed else "")
            rows.append(row)
    return rows


# ----------------------------------------------------------------------------------------
# 6. Skin width
# ----------------------------------------------------------------------------------------

def small_pour_scene(skin, quick):
    """data/scenes/tests/small_pour.toml without its settle test, to a fixed end time (the
    final states are compared particle by particle): 100 glass grains (spheres, cubes,
    tetrahedra) in a narrow cylinder. The quick version pours 30 for 0.1 s."""
    scene = {"simulation": simulation(0.1 if quick else 0.4, 0.025, skin=skin)}
    scene.update(materials())
    scene["shape"] = [{"name": "ball", "type": "sphere", "radius": 0.002},
                      {"name": "cube", "type": "cuboid", "edges": [0.0035, 0.0035, 0.0035]},
                      {"name": "tet", "type": "tetrahedron", "edge": 0.005}]
    scene["vessel"] = {"radius": 0.02, "height": 0.08, "material": "steel"}
    scene["insertion"] = [{"count": 30 if quick else 100,
                           "shapes": {"ball": 0.4, "cube": 0.3, "tet": 0.3}, "material": "glass",
                           "region": {"radius": 0.019, "z_min": 0.001, "z_max": 0.04}, "seed": 7}]
    return scene


def sweep_skin(runner, quick):
    settings = [0.0, 0.1, 1.0] if quick else [0.0, 0.05, 0.1, 0.2, 0.5, 1.0]
    ref_skin = 0.1
    runs = {s: runner.run(f"skin_{s:g}", small_pour_scene(s, quick)) for s in settings}
    ref_report, ref_parts = runs[ref_skin]
    d = ref_report["packing"]["mean_diameter_m"]
    ref_phi = ref_report["packing"]["overall_solid_fraction"]
    rows = []
    for s in settings:
        report, parts = runs[s]
        dx = max(math.dist(p["position"], q["position"]) for p, q in zip(parts, ref_parts)) / d
        phi = report["packing"]["overall_solid_fraction"]
        rows.append(cost_row("skin", "small_pour", f"{s:g}", report, error=f"{dx:.6g}",
                             error_kind="largest |x - x_ref| / d over particles at the end",
                             reference=f"skin_fraction {ref_skin:g}",
                             error2=f"{abs(phi - ref_phi):.6g}",
                             error2_kind="|phi - phi_ref|, overall solid fraction",
                             cost_from="same run",
                             note="; ".join(filter(None, [
                                 cost_row("", "", "", report)["note"],
                                 "bit-identical final state" if dx == 0 else ""]))))
    return rows


# ----------------------------------------------------------------------------------------
# Results: CSV, chart, recommendations
# ----------------------------------------------------------------------------------------

def fnum(x):
    try:
        v = float(x)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def cost_of(row):
    """The cost axis: time per contact for the contact-point methods, time per
    particle-step on the bed for the hulls, wall time of the run otherwise."""
    if row["knob"] in ("contact", "limits", "towers"):
        return fnum(row["us_per_contact"])
    if row["knob"] == "facets":
        rate = fnum(row["particle_steps_per_s"])
        return 1e6 / rate if rate else None
    if row["knob"] == "stiffness_cubes" and fnum(row.get("cpu_s")):
        # The cube pours run two at a time beside other jobs: their CPU time is the cost
        # that does not depend on what else the machine is doing.
        return fnum(row["cpu_s"])
    return fnum(row["run_wall_s"])


TITLES = {
    "dt": "time_step_fraction (dt / t_c): binary impacts",
    "stiffness": "collision_time (s), dt following: core pour",
    "stiffness_cubes": "collision_time (s): cube pour, coherence on and off (gjk)",
    "facets": "facets of cylinders and ellipsoids",
    "contact": "[contact] point: the stability suite",
    "limits": "[contact] point: the near-limit suite, by collision time",
    "towers": "[contact] point: the towers and stacks, by collision time",
    "skin": "skin_fraction: small pour",
}
XLABELS = {"stiffness_cubes": "cost: CPU time of the run (s), 1 thread",
           "contact": "cost: narrow phase + walls per contact per step (µs)",
           "limits": "cost: narrow phase + walls per contact per step (µs)",
           "towers": "cost: narrow phase + walls per contact per step (µs)",
           "facets": "cost: µs per particle-step in a settled bed, 1 thread"}
YLABELS = {
    "dt": "error of e (head-on) or of the rebound (oblique), worst pair",
    "stiffness": "|phi - phi(stiffest)|, solid fraction",
    "stiffness_cubes": "|phi - phi(stiffest, coherent)|, core solid fraction",
    "facets": "resting height against the analytic shape (/ d)",
    "contact": "largest tilt in the rest cases (deg)",
    "limits": "cases failed (of 18)",
    "towers": "towers failed (of 32)",
    "skin": "largest position difference from skin 0.1 (/ d)",
}


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, NullFormatter

    knobs = [k for k in SWEEPS if any(r["knob"] == k for r in rows)]
    if not knobs:
        print("nothing to plot")
        return
    ncol = min(3, len(knobs))
    nrow = math.ceil(len(knobs) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.8 * ncol, 4.8 * nrow), squeeze=False)
    for ax in axes.flat[len(knobs):]:
        ax.axis("off")
    for ax, knob in zip(axes.flat, knobs):
        rs = [r for r in rows if r["knob"] == knob]
        bound = BOUNDS[knob][0]
        positive = [fnum(r["error"]) for r in rs if (fnum(r["error"]) or 0) > 0]
        # Errors of exactly zero (the reference itself, bit-identical runs) cannot go on a
        # log axis: they are drawn on a dotted floor below everything else and marked.
        floor = min(positive + [bound]) / 10
        for case in dict.fromkeys(r["case"] for r in rs):
            pts = []
            for r in rs:
                if r["case"] != case or cost_of(r) is None:
                    continue
                e = fnum(r["error"])
                label = r["setting"]
                if knob == "stiffness_cubes" and "seed" in case:
                    label = label.split()[0]     # the seeds crowd the panel; t_c is enough
                if e is None:
                    label += " (stopped)"
                elif e <= 0:
                    label += " (=0)"
                if "failed" in r["status"]:
                    label += f" [{r['status'].split(' of')[0]} failed]"
                # The cube panel's many seed points stay legible without their overlaps.
                if ((knob == "stiffness" or (knob == "stiffness_cubes" and "seed" not in case))
                        and fnum(r["largest_overlap_fraction"]) is not None):
                    label += f", ov {fnum(r['largest_overlap_fraction']):.1%}"
                pts.append((cost_of(r), floor if e is None or e <= 0 else e, label))
            if not pts:
                continue
            # Lines join the settings in the sweep's order; separate runs stay points.
            style = ("s" if case in ("seed_floor", "gjk_seed_floor", "stability_suite")
                     or knob in ("limits", "towers") else "o-")
            ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=case, ms=5)
            for x, y, label in pts:
                ax.annotate(label, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
        xs = [cost_of(r) for r in rs if cost_of(r)]
        # A log axis only where the costs span a decade; a narrow range reads better linear.
        ax.set_xscale("log" if xs and max(xs) > 10 * min(xs) else "linear")
        ax.set_yscale("log")
        ax.axhline(bound, color="k", lw=0.8, ls="--")
        ax.annotate(f"bound {bound:g}", (0.01, bound), xycoords=("axes fraction", "data"),
                    va="bottom", fontsize=7)
        ax.axhline(floor, color="0.6", lw=0.6, ls=":")
        ax.annotate("exactly 0", (0.01, floor), xycoords=("axes fraction", "data"),
                    va="bottom", fontsize=7, color="0.4")
        seed = [fnum(r["error"]) for r in rs
                if r["case"] in ("seed_floor", "gjk_seed_floor") and fnum(r["error"])]
        if seed:
            ax.axhline(max(seed), color="tab:red", lw=0.6, ls="-.")
            ax.annotate("seed-to-seed", (0.01, max(seed)), xycoords=("axes fraction", "data"),
                        va="bottom", fontsize=7, color="tab:red")
        fmt = FuncFormatter(lambda v, _: f"{v:g}")
        for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, "log")):
            if scale == "log":
                axis.set_major_formatter(fmt)
                axis.set_minor_formatter(NullFormatter())
        ax.margins(x=0.25)
        ax.set_xlabel(XLABELS.get(knob, "cost: run wall time (s), 1 thread"), fontsize=8)
        ax.set_ylabel(YLABELS[knob], fontsize=8)
        ax.set_title(TITLES[knob], fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("cdem: cost against error for each knob (points labelled with the setting)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def limitsTc(rs):
    """The collision time a near-limit panel is judged at: the default's, else the stiffest
    one its rows have (the towers are run at 5e-4 s for every method)."""
    tcs = {fnum(r["case"].split()[1]) for r in rs}
    return LIMITS_DEFAULT_TC if LIMITS_DEFAULT_TC in tcs or not tcs else min(tcs)


def recommend(rows):
    """Per knob: the cheapest setting whose every case is under the knob's bound, as
    (setting, summed cost, its rows), or None."""
    picks = {}
    for knob in SWEEPS:
        rs = [r for r in rows if r["knob"] == knob and r["case"] != "seed_floor"]
        if knob in ("limits", "towers"):
            # The method that fails fewest cases at the default's collision time; the
            # cheaper on a tie.
            at = [r for r in rs if fnum(r["case"].split()[1]) == limitsTc(rs) and cost_of(r) is not None]
            if at:
                r = min(at, key=lambda r: (fnum(r["error"]), cost_of(r)))
                picks[knob] = (r["setting"], cost_of(r), [r])
            continue
        if knob == "facets":
            rs = [r for r in rs if r["setting"] != "0"]   # the reference is not a candidate
        if knob == "stiffness_cubes":
            rs = [r for r in rs if r["case"] == "cube_pour"]   # the default, coherence on
        if not rs:
            continue
        bound = BOUNDS[knob][0]
        best = None
        for setting in dict.fromkeys(r["setting"] for r in rs):
            srs = [r for r in rs if r["setting"] == setting]
            ok = all(fnum(r["error"]) is not None and fnum(r["error"]) <= bound for r in srs)
            if knob == "contact":
                ok = ok and all(r["status"] == "all passed" for r in srs)
            if knob in ("stiffness", "stiffness_cubes"):
                ok = ok and all((fnum(r["largest_overlap_fraction"]) or 0) <= STIFFNESS_OVERLAP_BOUND
                                for r in srs)
            costs = [cost_of(r) for r in srs]
            if not ok or None in costs:
                continue
            cost = sum(costs)
            if best is None or cost < best[1]:
                best = (setting, cost, srs)
        picks[knob] = best
    return picks


def cube_text(rows, pick):
    """The cube pour's line: the softest converged setting and its cost with contact
    coherence (after) and without (before), with the seed-to-seed spread beside it."""
    rs = [r for r in rows if r["knob"] == "stiffness_cubes"]
    floor = [fnum(r["error"]) for r in rs if r["case"] in ("seed_floor", "gjk_seed_floor")
             and fnum(r["error"]) is not None]
    floor_txt = f"{max(floor):.2g}" if floor else "not measured"
    ref = next((r["reference"] for r in rs if r["case"] == "cube_pour"), "")
    count = next((r["particles"] for r in rs if r["particles"]), "?")
    head = (f"- `collision_time` for cubes ({count} cubes; reference: {ref}): "
            f"the softest contacts whose core solid fraction is within 0.005 of the "
            f"stiffest coherent run, overlaps below {STIFFNESS_OVERLAP_BOUND:.0%}: ")
    if not pick:
        return head + f"**none within the bound**; the seed-to-seed spread is {floor_txt}."
    setting, _, srs = pick

    def runs(cases):
        return [r for r in rs if r["case"] in cases and r["setting"].split()[0] == setting
                and cost_of(r) is not None]
    on, off = runs(("cube_pour", "seed_floor")), runs(("cube_pour_gjk", "gjk_seed_floor"))
    after = statistics.mean(cost_of(r) for r in on)
    # Paired by seed: the same insertion, run with and without coherence.
    seed = {r["setting"].split()[-1] if "seed" in r["setting"] else str(CUBE_SEED): cost_of(r)
            for r in on}
    pairs = [cost_of(r) / seed[k] for r in off
             for k in [r["setting"].split()[-1] if "seed" in r["setting"] else str(CUBE_SEED)]
             if k in seed]
    if off:
        before_cost = statistics.mean(cost_of(r) for r in off)
        before = (f"{before_cost:.3g} s with coherence off (GJK every step; mean of "
                  f"{len(off)}), {before_cost / after:.2f} times"
                  + (f" (paired by seed: {', '.join(f'{x:.2f}' for x in pairs)})" if pairs else ""))
    else:
        before = "coherence off not run at this setting"
    stiff = [r for r in rs if r["case"] == "cube_pour" and r["error"] == "0"]
    txt = head + (f"**{setting} s** (deviation {fnum(srs[0]['error']):.2g}); it costs "
                  f"{after:.3g} s CPU with contact coherence (mean of {len(on)} seed"
                  f"{'s' if len(on) > 1 else ''}) "
                  f"against {before}.")
    if stiff and stiff[0]["setting"] == setting:
        txt += " That is the stiffest setting itself: no softer one was within the bound."
    if floor and max(floor) > BOUNDS["stiffness_cubes"][0]:
        txt += (f" The seed-to-seed spread of the same pour is {floor_txt}, above the bound, "
                f"so the sweep does not resolve a deviation of 0.005.")
    else:
        txt += f" The seed-to-seed spread of the same pour is {floor_txt}."
    return txt


def recommendation_text(rows):
    """The "recommended defaults" paragraph of README.md with its numbers filled in."""
    picks = recommend(rows)
    have = {r["knob"] for r in rows}

    def pick(knob, unit=""):
        if knob not in have:
            return "(not run)"
        p = picks.get(knob)
        return f"**{p[0]}{unit}**" if p else "**none within the bound**"

    def worst(knob, unit=""):
        p = picks.get(knob)
        return f"{max(fnum(r['error']) for r in p[2]):.2g}{unit}" if p else "-"

    def cost(knob, unit=" s"):
        p = picks.get(knob)
        return f"{p[1]:.3g}{unit}" if p else "-"

    def setting_cost(knob, setting, unit=" s"):
        cs = [cost_of(r) for r in rows if r["knob"] == knob and r["setting"] == setting
              and r["case"] != "seed_floor"]
        return f"{sum(cs):.3g}{unit}" if cs and None not in cs else "-"

    floor = [fnum(r["error"]) for r in rows
             if r["case"] == "seed_floor" and r["knob"] == "stiffness"]
    floor_txt = f"{max(floor):.2g}" if floor else "not measured"
    ref_skin = "0.1"
    lines = [
        "## Recommended defaults",
        "",
        "(Filled in by run.py from results.csv; bounds as stated in README.md.)",
        "",
        f"- `time_step_fraction`: the largest step with the restitution of head-on sphere "
        f"and cube impacts within 1 % of the analytic e, and oblique cube rebounds within "
        f"1 % of the finest step: {pick('dt')} (worst error {worst('dt')}; the current "
        f"default 0.025 costs {setting_cost('dt', '0.025')} against "
        f"{cost('dt')} over the three impact scenes). Pours of polyhedra need more "
        f"margin than isolated impacts (see README.md).",
        f"- `collision_time`: the softest contacts whose core solid fraction is within "
        f"0.005 of the stiffest run, with overlaps below {STIFFNESS_OVERLAP_BOUND:.0%} of "
        f"the particle size: {pick('stiffness', ' s')} (deviation {worst('stiffness')}, "
        f"{cost('stiffness')} wall against {setting_cost('stiffness', '0.0001')} at "
        f"1e-4 s); the seed-to-seed spread of the same pour is {floor_txt}, so smaller "
        f"deviations are not resolved.",
        cube_text(rows, picks.get("stiffness_cubes")) if "stiffness_cubes" in have else
        "- `collision_time` for cubes: (not run)",
        f"- `facets`: the coarsest polyhedral cylinder and ellipsoid whose resting "
        f"heights are within 1e-3 d of the analytic shape: {pick('facets')} (deviation "
        f"{worst('facets', ' d')}; {cost('facets', ' µs')} per particle-step on the beds, "
        f"cylinder and ellipsoid together, against {setting_cost('facets', '0', ' µs')} "
        f"for the analytic shapes, facets = 0).",
        f"- `[contact] point`: the cheapest method that passes the whole stability suite "
        f"with rest tilts below 0.5 deg: {pick('contact')} "
        f"({cost('contact', ' µs per contact')}).",
        f"- `[contact] point` near the limits of statics: the method that fails fewest cases "
        f"of the near-limit suite at t_c = {LIMITS_DEFAULT_TC:g} s: {pick('limits')} "
        f"({worst('limits')} failed, {cost('limits', ' µs per contact')}).",
        f"- `[contact] point` for towers and stacks: the method that fails fewest of them at "
        f"t_c = {limitsTc([r for r in rows if r['knob'] == 'towers']):g} s: {pick('towers')} ({worst('towers')} failed, "
        f"{cost('towers', ' µs per contact')}).",
        f"- `skin_fraction`: the cheapest skin whose final state matches skin {ref_skin} "
        f"within 1e-3 d: {pick('skin')} ({cost('skin')} wall against "
        f"{setting_cost('skin', ref_skin)} at {ref_skin}).",
        "",
    ]
    return "\n".join(lines)


def read_csv(path):
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({c: r.get(c, "") for c in COLUMNS})
    print(f"wrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", help="comma-separated sweeps: " + ",".join(SWEEPS))
    ap.add_argument("--quick", action="store_true",
                    help="fewer settings and shorter runs, a smoke test (writes *_quick files)")
    ap.add_argument("--plot-only", action="store_true", help="redraw from the CSV, run nothing")
    ap.add_argument("--cdem", default=os.environ.get("CDEM", "build/release/app/cdem"),
                    help="the cdem binary (default: $CDEM or build/release/app/cdem)")
    ap.add_argument("--work", default="out/speed_accuracy",
                    help="folder for generated scenes and runs (default out/speed_accuracy)")
    ap.add_argument("--results", default=str(HERE),
                    help="folder for the CSV, chart and recommendations (default: this folder)")
    ap.add_argument("--threads", type=int, default=1, help="threads per run (default 1)")
    ap.add_argument("--reuse", action="store_true",
                    help="keep the runs whose scene is unchanged and that finished, with "
                         "their measured costs (only with the same binary)")
    ap.add_argument("--nice", type=int, default=19,
                    help="raise this process's niceness by N first (default 19; 0 = leave it)")
    ap.add_argument("--samples", type=int, default=400000,
                    help="sample points of cdem analyze for the stiffness sweep's solid fraction")
    ap.add_argument("--stability-scenes", default="data/scenes/stability",
                    help="scenes of the stability suite")
    ap.add_argument("--stability-csv",
                    help="use this CSV of an earlier `cdem stability` run instead of running it")
    ap.add_argument("--limits-csv",
                    help="use this limits.csv of an earlier `cdem stability --suite limits` run")
    ap.add_argument("--jobs", type=int, default=2,
                    help="cases of the near-limit suite, or cube pours, run at once (default 2)")
    args = ap.parse_args()

    only = SWEEPS if not args.only else [s.strip() for s in args.only.split(",") if s.strip()]
    bad = [s for s in only if s not in SWEEPS]
    if bad:
        ap.error(f"unknown sweep(s) {', '.join(bad)}; choose from {', '.join(SWEEPS)}")
    # One run of the near-limit suite makes both its panels.
    if "limits" in only or "towers" in only:
        only = list(dict.fromkeys(only + ["limits", "towers"]))

    suffix = "_quick" if args.quick else ""
    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    csv_path = results / f"results{suffix}.csv"
    png_path = results / f"speed_accuracy{suffix}.png"
    md_path = results / f"recommended{suffix}.md"

    if not args.plot_only:
        cdem = Path(args.cdem).resolve()
        if not cdem.exists():
            ap.error(f"no cdem binary at {cdem} (give --cdem or set CDEM)")
        if args.nice > 0:
            os.nice(args.nice)    # children inherit it
        runner = Runner(cdem, Path(args.work).resolve() / ("quick" if args.quick else "full"),
                        args.threads, args.reuse)
        rows = [r for r in read_csv(csv_path) if r["knob"] not in only]
        t0 = time.perf_counter()
        for sweep in SWEEPS:
            # The towers come with the near-limit suite's run.
            if sweep not in only or sweep == "towers":
                continue
            print(f"== {sweep}", flush=True)
            ts = time.perf_counter()
            if sweep == "dt":
                new = sweep_dt(runner, args.quick)
            elif sweep == "stiffness":
                new = sweep_stiffness(runner, args.quick, args.samples)
            elif sweep == "stiffness_cubes":
                new = sweep_stiffness_cubes(runner, args.quick, args.samples, args.jobs)
            elif sweep == "facets":
                new = sweep_facets(runner, args.quick)
            elif sweep == "contact":
                new = sweep_contact(runner, args.quick, args.stability_scenes, args.stability_csv)
            elif sweep == "limits":
                new = sweep_limits(runner, args.quick, args.limits_csv, args.jobs)
            else:
                new = sweep_skin(runner, args.quick)
            print(f"== {sweep}: {time.perf_counter() - ts:.1f} s", flush=True)
            rows += new
            # Written after every sweep, so a long run that is interrupted keeps its results.
            rows.sort(key=lambda r: SWEEPS.index(r["knob"]))
            write_csv(csv_path, rows)
        print(f"all sweeps: {time.perf_counter() - t0:.1f} s")
    rows = read_csv(csv_path)
    if not rows:
        sys.exit(f"no results in {csv_path}")
    plot(rows, png_path)
    text = recommendation_text(rows)
    md_path.write_text(text)
    print(f"wrote {md_path}\n")
    print(text)


if __name__ == "__main__":
    main()
