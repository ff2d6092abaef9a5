"""convex-dem from Python: scenes, worlds that step, checkpoints, and the packing analysis.

    import cdem
    scene = cdem.Scene.from_file("data/scenes/tests/small_pour.toml")
    world = cdem.World(scene)
    world.run(end_time=0.1)                  # 'end_time', 'settled', ...
    world.positions                          # (N, 3) view of the world's own array (m)
    cdem.analyze(world)["summary"]["mean_coordination"]

docs/python.md is the reference: every class, its arrays and their layout, threads and the
GIL, and how to install the module.
"""
import json as _json
import os as _os

# As the cdem command does: OpenMP's waiting threads sleep instead of spinning on the cores
# that other jobs need. libgomp reads this once, as it loads with the extension below.
if "OMP_WAIT_POLICY" not in _os.environ and "GOMP_SPINCOUNT" not in _os.environ:
    _os.environ["OMP_WAIT_POLICY"] = "PASSIVE"

import numpy as _np  # noqa: E402

from ._core import CONTACT_TYPES, Error, InputError, Scene, World, WriteError  # noqa: E402
from ._core import _analyze  # noqa: E402
from ._toml import to_toml  # noqa: E402

__all__ = ["Scene", "World", "analyze", "to_toml", "Error", "InputError", "WriteError", "CONTACT_TYPES"]


def _scene_from_dict(scene, source="<dict>"):
    """Scene.from_dict(scene, source='<dict>') -> Scene

    scene: the scene as a dict with the keys and tables of a scene file (data/scenes/demo.toml):
        {"simulation": {"end_time": 0.3}, "material": [{"name": "glass", "density": 2500.0}], ...}
        Lists of dicts are the arrays of tables ([[material]], [[shape]], ...); tuples and
        NumPy arrays are arrays. It is written as TOML (cdem.to_toml shows the text) and read
        by the same parser, so a bad key raises the same cdem.InputError as in a file, naming
        the key path; its line and column are those of cdem.to_toml(scene).
    source: the name messages give (default '<dict>'); mesh files are found relative to its
        folder (default: the current folder).
    """
    return Scene.from_toml(to_toml(scene), source)


Scene.from_dict = staticmethod(_scene_from_dict)


def _profile(p, x):
    out = {k: v for k, v in p.items() if k not in (x, "solid_fraction", "standard_error", "particles", "sparse")}
    out["x"] = _np.array(p[x], dtype=float)
    out["solid_fraction"] = _np.array(p["solid_fraction"], dtype=float)
    out["standard_error"] = _np.array(p["standard_error"], dtype=float)
    out["particles"] = _np.array(p["particles"], dtype=_np.int64)
    out["sparse"] = _np.array(p["sparse"], dtype=bool)
    return out


def _order(o):
    bins = o["bins"]
    out = {k: v for k, v in o.items() if k != "bins"}
    out["x"] = _np.array([b["x"] for b in bins], dtype=float)
    out["particles"] = _np.array([b["particles"] for b in bins], dtype=_np.int64)
    out["sparse"] = _np.array([b["sparse"] for b in bins], dtype=bool)
    for k in ("p2_vertical", "p2_vertical_error", "p2_wall", "p2_wall_error"):
        out[k] = _np.array([b[k] for b in bins], dtype=float).reshape(len(bins), 3)
    for k in ("order", "order_error", "mechanical_coordination", "mechanical_coordination_error",
              "fabric_anisotropy", "fabric_anisotropy_error"):
        out[k] = _np.array([_np.nan if b[k] is None else b[k] for b in bins], dtype=float)
    out["contacts"] = _np.array([b["contacts"] for b in bins], dtype=_np.int64)
    return out


def analyze(source, *, bottom=2.0, wall=2.0, top=2.0, samples=100000, seed=1, threads=1, bin_width=0.1,
            order_bin_width=0.25, min_bin_particles=20, min_order_bin_particles=10):
    """analyze(source, *, bottom=2.0, ...) -> dict: the measures of `cdem analyze`, from the same code.

    source: a World (its current state), or the path of a packing.toml a run wrote or of any
        scene with a [vessel] (its initial state).
    options (keywords, as `cdem analyze`'s):
        bottom=2.0, wall=2.0, top=2.0: the core leaves out this many mean equivalent diameters
            d at the bottom, at the wall and below the bed's top.
        samples=100000: sample points per solid-fraction estimate (>= 1000; standard error
            <= 0.5 / sqrt(samples)).
        seed=1: seed of the sample points.
        threads=1: threads testing the points (0: all cores; the same answer on any).
        bin_width=0.1: of the solid-fraction profiles (d).
        order_bin_width=0.25: of the order profile against the wall distance (d).
        min_bin_particles=20, min_order_bin_particles=10: bins reached by fewer particles are
            marked sparse.

    Returns analysis.json as `cdem analyze` writes it (numbers to its 6 significant digits;
    null, a value not measured, is None), with its lists as NumPy arrays:
        radial_profile, axial_profile: x (bin centres, distance from the wall or height / d),
            solid_fraction, standard_error, particles, sparse (bool), and reason if not measured;
        radial_order: x, particles, sparse, p2_vertical, p2_vertical_error, p2_wall,
            p2_wall_error ((bins, 3), one column per principal axis), and per bin the order
            parameter of order_kind (order, order_error), the load-bearing coordination and the
            contacts' fabric anisotropy with their errors, contacts;
        coordination_histogram: [k] particles with k particle contacts;
        normal_force_distribution: force_over_mean (bin centres), density;
        summary: the scalars, with settled and state (was the bed at rest: its kinetic energy
            and largest speed against the [settle] limits, and a warning if not), the fabric
            tensor and its anisotropy, the load-bearing coordination without rattlers, the
            normal forces' mean and spread, and per shape the order parameter its symmetry
            suits (order_kind, order, order_error);
    and per_particle, at full precision: coordination, wall_contacts (int32), p2_vertical and
    p2_wall ((N, 3)), cubatic, wall_distance (m).
    Raises cdem.InputError for a file that cannot be read, cdem.Error without a [vessel].
    """
    text, per_particle = _analyze(source, bottom=bottom, wall=wall, top=top, samples=samples, seed=seed,
                                  threads=threads, bin_width=bin_width, order_bin_width=order_bin_width,
                                  min_bin_particles=min_bin_particles,
                                  min_order_bin_particles=min_order_bin_particles)
    a = _json.loads(text)
    a["radial_profile"] = _profile(a["radial_profile"], "distance_from_wall_d")
    a["axial_profile"] = _profile(a["axial_profile"], "height_d")
    a["radial_order"] = _order(a["radial_order"])
    a["coordination_histogram"] = _np.array(a["coordination_histogram"], dtype=_np.int64)
    forces = a["normal_force_distribution"]
    for k in ("force_over_mean", "density"):
        forces[k] = _np.array(forces[k], dtype=float)
    a["per_particle"] = per_particle
    return a
