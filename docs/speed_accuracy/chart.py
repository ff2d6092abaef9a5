#!/usr/bin/python3
"""Speed against accuracy: what each cost knob of cdem buys.

run.sh beside this script runs the study: the studies of studies/ with `cdem sweep` and
the stability suites with `cdem stability`, each into its folder of out/speed_accuracy.
This script reads those folders, takes the cost of every run from its report.json (wall
seconds, particle-steps per second) and measures its error against a reference that is
computed, never assumed: an analytic answer where one exists, otherwise the finest
setting of the same sweep.

    /usr/bin/python3 docs/speed_accuracy/chart.py                   # every sweep run so far
    /usr/bin/python3 docs/speed_accuracy/chart.py --only dt,skin    # some sweeps
    /usr/bin/python3 docs/speed_accuracy/chart.py --plot-only       # redraw from the CSV

Run it from the project root. Results: docs/speed_accuracy/results.csv, speed_accuracy.png
and recommended.md. A sweep whose folders are there replaces its own rows in the CSV; the
rows of the others are kept.

Sweeps (names for --only): dt, stiffness, stiffness_cubes, facets, contact, limits, skin;
README.md beside this script says what each measures.
"""
import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
SWEEPS = ["dt", "stiffness", "stiffness_cubes", "facets", "contact", "limits", "towers", "skin"]

# The folders under --work that each sweep reads, as run.sh makes them: a cdem sweep
# folder per study of studies/ (named as the study), or a cdem stability folder. The
# sweep is measured when its first list is all there; the second adds rows if present.
FOLDERS = {
    "dt": (["dt_sphere_pair", "dt_cube_face", "dt_cube_oblique"], []),
    "stiffness": (["stiffness"], ["stiffness_seed_floor"]),
    "stiffness_cubes": (["stiffness_cubes"], ["stiffness_cubes_gjk"]),
    "facets": (["facets_rest_cylinder", "facets_cost_cylinder", "facets_rest_ellipsoid",
                "facets_cost_ellipsoid"], []),
    "contact": (["stability"], []),
    "limits": (["limits"], []),
    "skin": (["skin"], []),
}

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

COLUMNS = ["knob", "case", "setting", "status", "run_wall_s", "cpu_s",
           "particle_steps_per_s", "steps", "particles", "time_step_s",
           "largest_overlap_fraction", "settled_at_s", "us_per_contact", "error", "error_kind",
           "reference", "error2", "error2_kind", "cost_from", "note"]


# ----------------------------------------------------------------------------------------
# The sweep folders
# ----------------------------------------------------------------------------------------

class Incomplete(Exception):
    """A sweep folder lacks a run its rows need: the sweep's rows in the CSV are kept."""


def read_toml(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def cases(work, study):
    """The cases of a cdem sweep folder, in the study's order: study.csv's rows (the case's
    name and its value of each axis) with `run`, the case's folder, and `cpu`, the run's
    CPU time from the folder's results.csv where cdem writes it."""
    folder = work / study
    if not (folder / "study.csv").exists():
        raise Incomplete(f"{folder} has no study.csv (run.sh runs the study)")
    results = {r["case"]: r for r in read_csv(folder / "results.csv")}
    rows = read_csv(folder / "study.csv")
    for r in rows:
        r["run"] = folder / "runs" / r["case"]
        r["cpu"] = results.get(r["case"], {}).get("run_cpu_s", "")
    return rows


def load_run(case):
    """A case's report.json, with exit_code 3 for a run that stopped (its last good state
    is in packing.toml), cpu_s (the run loop's CPU time, where cdem writes it) and the
    warnings of its log; and the final particles of packing.toml."""
    run = case["run"]
    report = json.loads((run / "report.json").read_text()) if (run / "report.json").exists() else {}
    status = report.get("status", "")
    if ((status not in ("end_time", "settled") and not status.startswith("stopped"))
            or not (run / "packing.toml").exists()):
        raise Incomplete(f"{case['case']} has not finished ({status or 'not run'})")
    report["exit_code"] = 3 if status.startswith("stopped") else 0
    cpu = report.get("run_cpu_s", case.get("cpu"))
    if fnum(cpu) is not None:
        report["cpu_s"] = fnum(cpu)
    log = run / "run.log"
    report["warnings"] = [ln.strip() for ln in (log.read_text().splitlines() if log.exists() else [])
                          if "warning" in ln.lower()]
    return report, read_toml(run / "packing.toml").get("particle", [])


def load_analysis(case, folder="analysis"):
    path = case["run"] / folder / "analysis.json"
    if not path.exists():
        raise Incomplete(f"{case['case']} has not been analysed (no {folder}/analysis.json)")
    return json.loads(path.read_text())


def scene_of(case):
    """The scene the case ran, as cdem sweep wrote it."""
    return read_toml(case["run"] / "scene.toml")


def cost_row(knob, case, setting, report, **extra):
    row = {c: "" for c in COLUMNS}
    row.update(knob=knob, case=case, setting=setting, status=report.get("status", ""),
               run_wall_s=report.get("run_wall_s", ""),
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


def d_sphere_equivalent(volume):
    return (6.0 * volume / math.pi) ** (1.0 / 3.0)


# ----------------------------------------------------------------------------------------
# 1. Time step over collision time
# ----------------------------------------------------------------------------------------

def sweep_dt(work):
    """The impact scenes (scenes/impact_*.toml) hold independent pairs, one per row, the
    two of a pair one after the other; their restitution, closing speed and cube edge are
    read from the scene."""
    rows = []
    for case in ("sphere_pair", "cube_face", "cube_oblique"):
        cs = cases(work, f"dt_{case}")
        results = {float(c["time_step_fraction"]): load_run(c) for c in cs}
        settings = list(results)
        finest = min(settings)
        scene = scene_of(cs[0])
        e_target = scene["interaction"][0]["restitution"]
        pairs = len(scene["particle"]) // 2
        v_rel = scene["particle"][0]["velocity"][0] - scene["particle"][1]["velocity"][0]
        ref_parts = results[finest][1]
        for f in settings:
            report, parts = results[f]
            if case in ("sphere_pair", "cube_face"):
                errs = []
                for i in range(pairs):
                    va, vb = parts[2 * i]["velocity"][0], parts[2 * i + 1]["velocity"][0]
                    e = (vb - va) / v_rel
                    errs.append(abs(e - e_target) / e_target)
                err, kind, ref = (max(errs), f"|e - e0|/e0, worst of {pairs} pairs",
                                  f"analytic e = {e_target}")
                err2, kind2 = sum(errs) / len(errs), "mean over pairs"
            else:
                a = scene["shape"][0]["edges"][0]
                errs = []
                for p, q in zip(parts, ref_parts):
                    dv = math.dist(p["velocity"], q["velocity"])
                    dw = math.dist(p["angular_velocity"], q["angular_velocity"]) * a / 2
                    errs.append((dv + dw) / v_rel)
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

def solid_fraction(analysis):
    """The core solid fraction of an analysis.json, or the overall one without a core."""
    summary = analysis["summary"]
    if summary.get("core_solid_fraction") is not None:
        return summary["core_solid_fraction"], "core"
    return summary["overall_solid_fraction"], "overall"


def sweep_stiffness(work):
    """studies/stiffness.toml: the sphere pour at each collision time (axis t_c), measured
    by its sweep's cdem analyze; studies/stiffness_seed_floor.toml: other insertion seeds
    at one of them, whose deviation from the main pour is the noise floor."""
    main = cases(work, "stiffness")
    runs = {float(c["t_c"]): load_run(c) + (load_analysis(c),) for c in main}
    settings = list(runs)
    stiffest = min(settings)
    samples = runs[stiffest][2]["samples"]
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
    if (work / "stiffness_seed_floor").exists():
        seed0 = scene_of(main[0])["insertion"][0]["seed"]
        by_tc = {}
        for c in cases(work, "stiffness_seed_floor"):
            tc, s = float(c["t_c"]), int(c["seed"])
            if tc not in runs:
                raise Incomplete(f"{c['case']}: stiffness has no run at {tc:g} s to compare with")
            rep, _ = load_run(c)
            phi = solid_fraction(load_analysis(c))[0]
            base = solid_fraction(runs[tc][2])[0]
            by_tc.setdefault(tc, [base]).append(phi)
            rows.append(cost_row("stiffness", "seed_floor", f"{tc:g} seed {s}", rep,
                                 error=f"{abs(phi - base):.6g}",
                                 error_kind=f"|phi - phi(seed {seed0})| at the same collision time",
                                 reference=f"collision_time {tc:g} s, seed {seed0}",
                                 error2=rep.get("largest_overlap_fraction", ""),
                                 error2_kind="largest overlap / particle size",
                                 cost_from="same run", note=f"phi = {phi:.5f}"))
        for tc, phis in by_tc.items():
            print(f"  seed-to-seed standard deviation of phi at {tc:g} s: "
                  f"{statistics.stdev(phis):.4f}")
    return rows


CUBE_SEED = 3               # the seed of the main series, coherent and GJK alike


def analyze_core1(cdem, case, samples):
    """The bed measured with 1 d left out instead of 2 (a core of 3 times the volume), as a
    check on whether the smaller core's sampling of few grains sets the spread; made once,
    in the case's folder beside its own analysis."""
    out = case["run"] / "analysis_core1"
    if not (out / "analysis.json").exists():
        cmd = [str(cdem), "analyze", str(case["run"] / "packing.toml"), "--out", str(out),
               "--samples", str(samples), "--no-plots", "--threads", "1",
               "--bottom", "1", "--wall", "1", "--top", "1"]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(f"{case['case']}: cdem analyze exited with {p.returncode}:\n{p.stderr}")
    return load_analysis(case, "analysis_core1")


def sweep_stiffness_cubes(work, cdem):
    """The stiffness sweep on cubes, with contact coherence (studies/stiffness_cubes.toml,
    the default: case cube_pour for seed 3, seed_floor for the other seeds) and without it
    (studies/stiffness_cubes_gjk.toml, GJK every step, the narrow phase before coherence:
    cube_pour_gjk and gjk_seed_floor), so that the cost of a converged packing is charted
    before and after. The reference is the coherent pour of seed 3 at the stiffest
    setting; the seed_floor rows measure the seed-to-seed spread at their stiffness. The
    GJK pours' costs pair with the coherent runs' of the same seeds, while their packings
    differ by chaos, so their deviations are more samples of the spread, not a change the
    coherence made."""
    done = {}   # (coherence, t_c, seed) -> [report, analysis, case]; then analysis_core1 for case
    studies = [("stiffness_cubes", True)]
    if (work / "stiffness_cubes_gjk").exists():
        studies.append(("stiffness_cubes_gjk", False))
    for study, coherence in studies:
        for c in cases(work, study):
            done[(coherence, float(c["t_c"]), int(c["seed"]))] = [load_run(c)[0], load_analysis(c), c]
    for _, analysis, c in done.values():
        if not analysis["summary"].get("core", {}).get("measured"):
            raise RuntimeError(f"{c['case']}: the bed has no core; the sweep needs one")
    for d in done.values():
        d[2] = analyze_core1(cdem, d[2], d[1]["samples"])
    settings = list(dict.fromkeys(tc for coh, tc, _ in done if coh))
    gjk_settings = list(dict.fromkeys(tc for coh, tc, _ in done if not coh))
    stiffest = min(settings)
    if (True, stiffest, CUBE_SEED) not in done:
        raise Incomplete(f"stiffness_cubes has no seed {CUBE_SEED}, the reference's")
    samples = done[(True, stiffest, CUBE_SEED)][1]["samples"]

    def phis(key):
        _, a, w = done[key]
        phi, kind = solid_fraction(a)
        return phi, kind, solid_fraction(w)[0]

    ref, ref_kind, ref_wide = phis((True, stiffest, CUBE_SEED))
    kind_txt = (f"|phi - phi_ref|, {ref_kind} solid fraction, 2 d left out ({samples} points)")
    rows = []

    def note(seed, phi, wide):
        return (f"phi = {phi:.5f}; seed {seed}; |phi - phi_ref| = {abs(phi - ref):.5f}; "
                f"1 d core phi = {wide:.5f} (ref {ref_wide:.5f})")

    for case, coherence, ts in (("cube_pour", True, settings),
                                ("cube_pour_gjk", False, gjk_settings)):
        for tc in ts:
            key = (coherence, tc, CUBE_SEED)
            if key not in done:
                continue
            phi, kind, wide = phis(key)
            report = done[key][0]
            rows.append(cost_row("stiffness_cubes", case, f"{tc:g}", report,
                                 error=f"{abs(phi - ref):.6g}", error_kind=kind_txt,
                                 reference=f"coherent pour, seed {CUBE_SEED}, collision_time "
                                           f"{stiffest:g} s (phi = {ref:.4f})",
                                 error2=report.get("largest_overlap_fraction", ""),
                                 error2_kind="largest overlap / particle size",
                                 cost_from="same run", note=note(CUBE_SEED, phi, wide)))
    for case, coherence in (("seed_floor", True), ("gjk_seed_floor", False)):
        for tc in settings:
            seeds = [s for coh, t, s in done if coh == coherence and t == tc and s != CUBE_SEED]
            if not seeds:
                continue
            if (coherence, tc, CUBE_SEED) not in done:
                raise Incomplete(f"no seed {CUBE_SEED} at {tc:g} s to compare seeds {seeds} with")
            base = phis((coherence, tc, CUBE_SEED))[0]
            for s in seeds:
                phi, kind, wide = phis((coherence, tc, s))
                report = done[(coherence, tc, s)][0]
                rows.append(cost_row("stiffness_cubes", case, f"{tc:g} seed {s}", report,
                                     error=f"{abs(phi - base):.6g}",
                                     error_kind=f"|phi - phi(seed {CUBE_SEED})| at the same "
                                                f"collision time, "
                                                f"{'coherent' if coherence else 'GJK'}",
                                     reference=f"collision_time {tc:g} s, seed {CUBE_SEED}",
                                     error2=report.get("largest_overlap_fraction", ""),
                                     error2_kind="largest overlap / particle size",
                                     cost_from="same run", note=note(s, phi, wide)))
    return rows


# ----------------------------------------------------------------------------------------
# 3. Hull resolution of cylinders and ellipsoids
# ----------------------------------------------------------------------------------------

def shape_d(shape):
    """The diameter of the sphere of the analytic shape's volume."""
    if shape["type"] == "cylinder":
        return d_sphere_equivalent(math.pi * (shape["diameter"] / 2) ** 2 * shape["length"])
    return d_sphere_equivalent(4 / 3 * math.pi * math.prod(shape["semi_axes"]))


def closed_heights(kind, scene):
    """The closed-form resting heights of a rest scene's bodies for the analytic shape
    (None for the held ones). cylinder: the first lies on its side on the floor (axis at
    R), the last in the groove of the two held ones (R sqrt 3 above their axes); ellipsoid:
    the first on the floor on its shortest axis (c), the last on the pole of the held one
    (2 c above its centre)."""
    shape = scene["shape"][0]
    if kind == "cylinder":
        r = shape["diameter"] / 2
        above = math.sqrt(3) * r
    else:
        r = shape["semi_axes"][2]
        above = 2 * r
    parts = scene["particle"]
    held = next(p["position"][2] for p in parts if p.get("fixed"))
    return [None if p.get("fixed") else r if i == 0 else held + above
            for i, p in enumerate(parts)]


def axis_of(p):
    """World direction of the body's z axis (the cylinder's axis, the ellipsoid's c)."""
    return rotate(p["orientation"], [0.0, 0.0, 1.0])


def elevation(p):
    """Angle (deg) of the body's symmetry axis above the horizontal."""
    return math.degrees(math.asin(min(1.0, abs(axis_of(p)[2]))))


def sweep_facets(work):
    """Resting heights of cylinders and ellipsoids against the analytic shape
    (studies/facets_rest_*.toml); the cost of each hull timed on a settled bed
    (studies/facets_cost_*.toml: the rest scenes have too few contacts)."""
    rows = []
    for kind in ("cylinder", "ellipsoid"):
        rest_cases = cases(work, f"facets_rest_{kind}")
        rest = {int(c["facets"]): load_run(c) for c in rest_cases}
        cost = {int(c["facets"]): load_run(c) for c in cases(work, f"facets_cost_{kind}")}
        settings = list(rest)
        if 0 not in rest or set(cost) != set(rest):
            raise Incomplete(f"facets_rest_{kind} and facets_cost_{kind} need the same "
                             f"settings, 0 among them")
        scene = scene_of(rest_cases[0])
        d = shape_d(scene["shape"][0])
        closed = closed_heights(kind, scene)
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

def sweep_contact(work):
    """cdem stability --suite comfortable runs each case of the suite with every method
    and writes stability.csv; one row here per method."""
    path = work / "stability" / "stability.csv"
    if not path.exists():
        raise Incomplete(f"no {path} (run.sh contact runs the suite)")
    source = "cdem stability"
    rows_in = read_csv(path)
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


def sweep_limits(work):
    """cdem stability --suite limits runs the near-limit suite (tipping, sliding, overhang,
    feature changes, energy) with every method at three collision times and writes
    limits.csv; one row here per method and collision time: the cases failed, and the
    cost per contact."""
    path = work / "limits" / "limits.csv"
    if not path.exists():
        raise Incomplete(f"no {path} (run.sh limits runs the suite)")
    source = "cdem stability --suite limits"
    # The hard landings are charted beside the suite, not counted in it; the towers have a
    # panel of their own.
    rows_all = [r for r in read_csv(path) if r["family"] != "impact"]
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

REF_SKIN = 0.1      # the skin the others are compared with


def sweep_skin(work):
    """studies/skin.toml: the small pour to a fixed end time at each skin; the final
    states are compared particle by particle."""
    runs = {float(c["skin_fraction"]): load_run(c) for c in cases(work, "skin")}
    if REF_SKIN not in runs:
        raise Incomplete(f"skin has no run at the reference skin {REF_SKIN:g}")
    ref_report, ref_parts = runs[REF_SKIN]
    d = ref_report["packing"]["mean_diameter_m"]
    ref_phi = ref_report["packing"]["overall_solid_fraction"]
    rows = []
    for s, (report, parts) in runs.items():
        dx = max(math.dist(p["position"], q["position"]) for p, q in zip(parts, ref_parts)) / d
        phi = report["packing"]["overall_solid_fraction"]
        rows.append(cost_row("skin", "small_pour", f"{s:g}", report, error=f"{dx:.6g}",
                             error_kind="largest |x - x_ref| / d over particles at the end",
                             reference=f"skin_fraction {REF_SKIN:g}",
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
        "(Filled in by chart.py from results.csv; bounds as stated in README.md.)",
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
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw the chart and recommendations from the CSV, read no runs")
    ap.add_argument("--work", default="out/speed_accuracy",
                    help="folder of the sweep folders that run.sh writes (default out/speed_accuracy)")
    ap.add_argument("--results", default=str(HERE),
                    help="folder for the CSV, chart and recommendations (default: this folder)")
    ap.add_argument("--cdem", default=os.environ.get("CDEM", "build/release/app/cdem"),
                    help="the cdem binary for the cube beds' second analysis (default: $CDEM or "
                         "build/release/app/cdem)")
    ap.add_argument("--nice", type=int, default=19,
                    help="raise this process's niceness by N first, for the analyses it starts "
                         "(default 19; 0 = leave it)")
    args = ap.parse_args()

    only = SWEEPS if not args.only else [s.strip() for s in args.only.split(",") if s.strip()]
    bad = [s for s in only if s not in SWEEPS]
    if bad:
        ap.error(f"unknown sweep(s) {', '.join(bad)}; choose from {', '.join(SWEEPS)}")
    # One run of the near-limit suite makes both its panels.
    if "limits" in only or "towers" in only:
        only = list(dict.fromkeys(only + ["limits", "towers"]))

    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    csv_path = results / "results.csv"
    png_path = results / "speed_accuracy.png"
    md_path = results / "recommended.md"

    if not args.plot_only:
        if args.nice > 0:
            os.nice(args.nice)    # children inherit it
        work = Path(args.work)
        measure = {"dt": lambda: sweep_dt(work), "stiffness": lambda: sweep_stiffness(work),
                   "stiffness_cubes": lambda: sweep_stiffness_cubes(work, Path(args.cdem).resolve()),
                   "facets": lambda: sweep_facets(work), "contact": lambda: sweep_contact(work),
                   "limits": lambda: sweep_limits(work), "skin": lambda: sweep_skin(work)}
        rows = read_csv(csv_path)
        for sweep in SWEEPS:
            # The towers come with the near-limit suite's run.
            if sweep not in only or sweep == "towers":
                continue
            missing = [f for f in FOLDERS[sweep][0] if not (work / f).is_dir()]
            if missing:
                print(f"== {sweep}: not run ({', '.join(missing)} not in {work}); its rows are kept")
                continue
            try:
                new = measure[sweep]()
            except Incomplete as e:
                print(f"== {sweep}: {e}; its rows are kept")
                continue
            print(f"== {sweep}: {len(new)} rows", flush=True)
            knobs = {sweep, "towers"} if sweep == "limits" else {sweep}
            rows = [r for r in rows if r["knob"] not in knobs] + new
        rows.sort(key=lambda r: SWEEPS.index(r["knob"]))
        write_csv(csv_path, rows)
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
