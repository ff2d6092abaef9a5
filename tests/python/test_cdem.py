"""The Python module cdem against known answers and against the cdem command.

Run by ctest (Python.Module) with PYTHONPATH at the build tree's python folder; CDEM names
the cdem executable for the comparisons with the command line, CDEM_TEST_OUT a scratch
folder. By hand: PYTHONPATH=build/release/python CDEM=build/release/app/cdem \
    /usr/bin/python3 -m unittest discover -s tests/python
"""
import gc
import json
import os
import pathlib
import shutil
import subprocess
import tempfile
import threading
import time
import tomllib
import unittest

import numpy as np

import cdem

SOURCE = pathlib.Path(__file__).resolve().parents[2]
SMALL_POUR = SOURCE / "data" / "scenes" / "tests" / "small_pour.toml"
CLI = os.environ.get("CDEM")
G = 9.81


def out_dir(name):
    base = os.environ.get("CDEM_TEST_OUT") or tempfile.gettempdir()
    d = pathlib.Path(base) / name
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    return d


def drop_scene(z0=0.4, dt=1e-4, end_time=0.2):
    """One sphere released at rest, nothing to touch."""
    return {
        "simulation": {"gravity": [0.0, 0.0, -G], "time_step": dt, "end_time": end_time},
        "output": {"directory": "out/python_drop"},
        "material": [{"name": "glass", "density": 2500.0}],
        "interaction": [{"materials": ["glass", "glass"], "collision_time": 1e-3, "restitution": 0.5,
                         "friction": 0.3}],
        "shape": [{"name": "ball", "type": "sphere", "radius": 0.005}],
        "particle": [{"shape": "ball", "material": "glass", "position": [0.0, 0.0, z0]}],
    }


def small_pour_dict():
    with open(SMALL_POUR, "rb") as f:
        return tomllib.load(f)


def run_cli(*args):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stderr


class EnergyLedger(unittest.TestCase):
    def test_the_ledger_and_the_contact_work_of_a_pour(self):
        # The small pour, grains landing: its ledger balances to the step's error (below 1e-3 of
        # what was dissipated), each of its losses is >= 0, and the contact-work diagnostic's
        # contacts put in, all together, as little over the window (below 1e-2 of what the
        # window dissipated; the two charge the losses of an impact's steps differently).
        world = cdem.World(cdem.Scene.from_dict(small_pour_dict()))
        world.step(30000)  # 0.056 s: the first grains have landed
        world.watch_contact_work(world.time_step * 5000)
        start = world.energy
        world.step(5000)
        e = world.energy
        for key in ("normal_dashpot", "tangential_dashpot", "friction", "rocking_dashpot", "dissipated"):
            self.assertGreaterEqual(e[key], 0.0, key)
        self.assertGreater(e["dissipated"], 0.0)
        self.assertLess(abs(e["residual"]), 1e-3 * e["dissipated"])
        self.assertAlmostEqual(e["elastic"], e["elastic_normal"] + e["elastic_tangential"] + e["elastic_rolling"],
                               delta=1e-15)
        w = world.contact_work
        self.assertAlmostEqual(w["end"] - w["start"], world.time_step * 5000, delta=1e-9)
        self.assertEqual(len(w["a"]), len(w["injected"]))
        self.assertGreater(len(w["a"]), 0)
        np.testing.assert_allclose(w["injected"], w["work"] + w["held"] + w["dissipated"], rtol=0, atol=1e-15)
        self.assertTrue(np.all(np.diff(w["injected"]) <= 0), "largest first")
        window = e["dissipated"] - start["dissipated"]
        self.assertGreater(window, 0.0)
        self.assertLess(abs(w["injected"].sum()), 1e-2 * window)
        self.assertLess(abs(e["residual"] - start["residual"]), 1e-2 * window)

    def test_the_contacts_carry_every_field_of_the_schema(self):
        world = cdem.World(cdem.Scene.from_dict(small_pour_dict()))
        world.step(30000)
        c = world.contacts
        m = len(c["a"])
        self.assertGreater(m, 0)
        for key in ("rolling_spring", "twisting_spring", "spring_tilt", "tangential_spring", "rocking",
                    "feature_a", "touching"):
            self.assertIn(key, c)
            self.assertEqual(c[key].shape[0], m, key)
        self.assertEqual(c["rocking"].shape, (m, 3, 3))
        self.assertNotIn("key", c)


class FreeFall(unittest.TestCase):
    def test_a_dropped_sphere_follows_free_fall(self):
        # Leapfrog (velocity Verlet) is exact for a constant acceleration: x_n = x0 - g t_n^2 / 2
        # and v_n = -g t_n at every step, so only rounding remains, ~ n eps |x| ~ 1e-13 m after
        # 2000 steps; 1e-10 m and 1e-10 m/s leave room for it and nothing else.
        world = cdem.World(cdem.Scene.from_dict(drop_scene()))
        self.assertEqual(world.run(), "end_time")
        t = world.time
        self.assertEqual(world.step_count, 2000)
        self.assertAlmostEqual(t, 0.2, delta=1e-12)
        self.assertAlmostEqual(world.positions[0, 2], 0.4 - 0.5 * G * t * t, delta=1e-10)
        self.assertAlmostEqual(world.velocities[0, 2], -G * t, delta=1e-10)
        np.testing.assert_array_equal(world.positions[0, :2], [0.0, 0.0])
        # Energy: all potential turned kinetic (m g h = m v^2 / 2 exactly for this motion).
        m = world.masses[0]
        self.assertAlmostEqual(world.kinetic_energy, 0.5 * m * (G * t) ** 2, delta=1e-12)
        self.assertFalse(world.settled)

    def test_step_and_max_steps(self):
        world = cdem.World(cdem.Scene.from_dict(drop_scene()))
        world.step(10)
        self.assertEqual(world.step_count, 10)
        self.assertEqual(world.run(max_steps=5), "step_limit")
        self.assertEqual(world.step_count, 15)
        self.assertAlmostEqual(world.time, 15 * world.time_step, delta=1e-15)


class Scenes(unittest.TestCase):
    def test_dict_and_toml_give_the_same_bits(self):
        d = small_pour_dict()
        self.assertEqual(tomllib.loads(cdem.to_toml(d)), d)
        a = cdem.World(cdem.Scene.from_file(SMALL_POUR))
        b = cdem.World(cdem.Scene.from_dict(d))
        c = cdem.World(cdem.Scene.from_toml(SMALL_POUR.read_text()))
        for w in (a, b, c):
            w.run(end_time=0.05)  # the first grains land at about 0.045 s
        self.assertGreater(len(a.contacts["a"]), 0)
        self.assertEqual(a.save_state(), b.save_state())
        self.assertEqual(a.save_state(), c.save_state())
        np.testing.assert_array_equal(a.positions, b.positions)

    def test_dict_writer_keeps_types_and_strings(self):
        d = {"a": {"s": 'q"\\\n\tü', "f": 1e-5, "i": 3, "b": True, "big": 1e300, "list": (1.0, 2),
                   "arr": np.array([0.5, 0.25]), "inline": {"x": 1.5}},
             "t": [{"k": 1}, {"k": 2, "sub": {"deep": [{"z": 1}]}}]}
        back = tomllib.loads(cdem.to_toml(d))
        self.assertEqual(back["a"]["s"], 'q"\\\n\tü')
        self.assertEqual(back["a"]["f"], 1e-5)
        self.assertEqual(back["a"]["big"], 1e300)
        self.assertEqual(back["a"]["list"], [1.0, 2])
        self.assertEqual(back["a"]["arr"], [0.5, 0.25])
        self.assertEqual(back["t"][1]["sub"]["deep"], [{"z": 1}])
        with self.assertRaisesRegex(TypeError, r"\['simulation'\]\['end_time'\]: None"):
            cdem.to_toml({"simulation": {"end_time": None}})

    def test_a_bad_key_is_an_input_error_naming_it_as_the_command_does(self):
        d = drop_scene()
        d["simulation"]["end_tme"] = 1.0
        with self.assertRaises(cdem.InputError) as caught:
            cdem.Scene.from_dict(d)
        e = caught.exception
        self.assertIsInstance(e, ValueError)
        self.assertIsInstance(e, cdem.Error)
        message = str(e)
        self.assertTrue(message.startswith("<dict>:"), message)
        self.assertIn("end_tme", message)
        self.assertIn("did you mean 'end_time'", message)
        if CLI:
            # The same scene as a file: the command's message is the module's, but for the name.
            scene = out_dir("python_bad_key") / "bad.toml"
            scene.write_text(cdem.to_toml(d))
            rc, err = run_cli("run", scene, "--out", scene.parent / "run", "--quiet")
            self.assertEqual(rc, 2)
            self.assertEqual(err.strip(), "error: " + message.replace("<dict>", str(scene), 1))
            with self.assertRaises(cdem.InputError) as from_file:
                cdem.Scene.from_file(scene)
            self.assertEqual(str(from_file.exception), message.replace("<dict>", str(scene), 1))

    def test_a_value_found_wrong_when_compiling_names_its_key_path(self):
        d = small_pour_dict()
        d["insertion"][0]["shapes"] = {"ball": 1.0, "cone": 1.0}
        with self.assertRaisesRegex(cdem.InputError, r"^<dict>:\d+:\d+: .*cone") as caught:
            cdem.Scene.from_dict(d)
        self.assertGreater(caught.exception.line, 0)

    def test_a_missing_file_and_a_failed_write(self):
        with self.assertRaises(cdem.InputError):
            cdem.Scene.from_file(SOURCE / "no_such_scene.toml")
        world = cdem.World(cdem.Scene.from_dict(drop_scene()))
        missing = out_dir("python_write") / "no_folder" / "checkpoint.bin"
        with self.assertRaises(cdem.WriteError) as caught:
            world.checkpoint(missing)
        self.assertIsInstance(caught.exception, OSError)
        self.assertEqual(caught.exception.filename, str(missing))

    def test_a_failed_step_is_an_error(self):
        # Two spheres meeting at 4 m/s overlap beyond max_overlap_fraction = 0.01.
        world = cdem.World(cdem.Scene.from_file(SOURCE / "data" / "scenes" / "tests" / "overlap_stop.toml"))
        with self.assertRaisesRegex(cdem.Error, "overlap"):
            world.run()


class State(unittest.TestCase):
    def test_save_and_restore_continue_bit_for_bit(self):
        scene = cdem.Scene.from_file(SMALL_POUR)
        a = cdem.World(scene)
        a.run(end_time=0.048)  # across the first landings, contacts with springs
        self.assertGreater(len(a.contacts["a"]), 0)
        state, steps = a.save_state(), a.step_count
        self.assertIsInstance(state, bytes)
        a.step(3000)
        b = cdem.World(scene)
        b.restore_state(state)
        self.assertEqual(b.step_count, steps)
        b.step(3000)
        self.assertEqual(a.save_state(), b.save_state())
        # Back into the world that saved it, from its own later state.
        a.restore_state(state)
        a.step(3000)
        self.assertEqual(a.save_state(), b.save_state())
        # A state of another scene is refused, and the world stays as it was.
        before = b.save_state()
        with self.assertRaises(cdem.Error):
            b.restore_state(cdem.World(cdem.Scene.from_dict(drop_scene())).save_state())
        self.assertEqual(b.save_state(), before)

    def test_checkpoint_and_restart_continue_bit_for_bit(self):
        out = out_dir("python_checkpoint")
        scene = cdem.Scene.from_file(SMALL_POUR)
        a = cdem.World(scene)
        a.run(end_time=0.048)
        self.assertGreater(len(a.contacts["a"]), 0)
        path = out / "checkpoint.bin"
        a.checkpoint(path)
        b = cdem.World.from_checkpoint(path, threads=2)
        self.assertEqual(b.save_state(), a.save_state())
        self.assertEqual(b.scene.text, SMALL_POUR.read_text())
        if CLI:
            # `cdem run --restart` takes the module's checkpoint, and the module the command's.
            rc, err = run_cli("run", "--restart", path, "--end-time", 0.055, "--out", out / "cli", "--quiet")
            self.assertEqual(rc, 0, err)
            c = cdem.World.from_checkpoint(out / "cli" / "checkpoint.bin")
            self.assertEqual(a.run(end_time=0.055), "end_time")
            self.assertEqual(c.step_count, a.step_count)
            self.assertEqual(c.save_state(), a.save_state())
        b.run(end_time=0.06)
        a.run(end_time=0.06)
        self.assertEqual(b.save_state(), a.save_state())


class Arrays(unittest.TestCase):
    def test_particle_arrays_are_views_that_follow_the_world(self):
        world = cdem.World(cdem.Scene.from_dict(drop_scene()))
        p = world.positions
        self.assertIs(p.base, world)
        self.assertEqual(p.shape, (1, 3))
        self.assertEqual(p.dtype, np.float64)
        self.assertFalse(p.flags.writeable)
        self.assertTrue(np.shares_memory(p, world.positions))
        with self.assertRaises(ValueError):
            p[0, 0] = 1.0
        z0 = p[0, 2]
        world.step(100)
        self.assertLess(p[0, 2], z0)
        self.assertEqual(p[0, 2], world.positions[0, 2])
        q = world.orientations
        self.assertEqual(q.shape, (1, 4))
        np.testing.assert_array_equal(q[0], [0.0, 0.0, 0.0, 1.0])  # x, y, z, w: the identity
        self.assertEqual(world.shape_ids.dtype, np.int32)
        self.assertEqual(world.fixed.dtype, np.bool_)
        # The array keeps the world alive: its values stay readable after the last reference.
        v, expected = world.velocities, world.velocities.copy()
        del world, p, q
        gc.collect()
        np.testing.assert_array_equal(v, expected)

    def test_views_stay_valid_through_insertions_and_restores(self):
        d = small_pour_dict()
        d["insertion"][0].update({"mode": "batches", "batches": 4, "interval": 0.005})
        world = cdem.World(cdem.Scene.from_dict(d))
        first = world.positions
        n0 = len(first)
        state = world.save_state()
        self.assertLess(n0, 100)
        world.run(end_time=0.02)
        self.assertEqual(world.particle_count, 100)
        now = world.positions
        # The first view sees the particles it was made with, where the world keeps them.
        self.assertTrue(np.shares_memory(first, now))
        np.testing.assert_array_equal(first, now[:n0])
        world.restore_state(state)
        np.testing.assert_array_equal(world.positions, first)
        self.assertEqual(world.particle_count, n0)

    def test_contacts_are_a_dict_of_arrays(self):
        world = cdem.World(cdem.Scene.from_file(SMALL_POUR))
        world.run(end_time=0.05)
        c = world.contacts
        m = len(c["a"])
        self.assertGreater(m, 0)
        self.assertEqual(c["point"].shape, (m, 3))
        np.testing.assert_allclose(np.linalg.norm(c["normal"], axis=1), 1.0, atol=1e-9)
        self.assertTrue(np.all(c["overlap"] > 0))
        wall = c["b"] < 0
        self.assertTrue(np.all(c["wall"][wall] >= 0) and np.all(c["wall"][~wall] == -1))
        self.assertTrue(np.all(c["a"][~wall] < c["b"][~wall]))
        self.assertTrue(set(c["type"]) <= set(range(len(cdem.CONTACT_TYPES))))


class Threads(unittest.TestCase):
    def test_the_gil_is_released_while_the_world_steps(self):
        count = [0]
        done = threading.Event()

        def spin():
            while not done.is_set():
                count[0] += 1

        def rate(seconds):
            c0, t0 = count[0], time.perf_counter()
            time.sleep(seconds)
            return (count[0] - c0) / (time.perf_counter() - t0)

        world = cdem.World(cdem.Scene.from_file(SMALL_POUR))
        t = threading.Thread(target=spin)
        t.start()
        try:
            alone = rate(0.3)
            c0, t0 = count[0], time.perf_counter()
            # progress_every long: the run takes the GIL back only at its end.
            while time.perf_counter() - t0 < 1.0:
                world.run(max_steps=200, progress_every=60)
            during = (count[0] - c0) / (time.perf_counter() - t0)
        finally:
            done.set()
            t.join()
        # Holding the GIL, the run would leave the thread ~0; free, it keeps most of its pace
        # (less on a loaded machine: half a core of two is enough).
        self.assertGreater(during, 0.1 * alone, f"thread {during:.3g}/s while stepping, {alone:.3g}/s alone")

    def test_progress_is_called_and_can_stop_or_raise(self):
        world = cdem.World(cdem.Scene.from_dict(drop_scene()))
        seen = []

        def progress(w):
            seen.append(w.step_count)
            return len(seen) < 3

        self.assertEqual(world.run(progress=progress, progress_every=1e-9), "stopped")
        self.assertIs(type(seen[0]), int)
        self.assertEqual(seen, [1, 2, 3])
        self.assertEqual(world.step_count, 3)

        def fail(w):
            raise KeyError("from the callback")

        with self.assertRaisesRegex(KeyError, "from the callback"):
            world.run(progress=fail, progress_every=1e-9)
        self.assertEqual(world.step_count, 4)

        def reenter(w):
            w.step()

        # One World takes one call at a time: a step from inside its own run is refused.
        with self.assertRaisesRegex(cdem.Error, "in use"):
            world.run(progress=reenter, progress_every=1e-9)
        self.assertEqual(world.step_count, 5)
        self.assertEqual(world.run(), "end_time")


@unittest.skipUnless(CLI, "CDEM (the cdem executable) is not set")
class Analysis(unittest.TestCase):
    def test_analyze_gives_what_cdem_analyze_writes(self):
        out = out_dir("python_analyze")
        rc, err = run_cli("run", SMALL_POUR, "--end-time", 0.02, "--quiet", "--threads", 1, "--out", out / "run")
        self.assertEqual(rc, 0, err)
        packing = out / "run" / "packing.toml"
        rc, err = run_cli("analyze", packing, "--no-plots", "--samples", 4000, "--out", out / "analysis")
        self.assertEqual(rc, 0, err)
        expected = json.loads((out / "analysis" / "analysis.json").read_text())
        got = cdem.analyze(packing, samples=4000)
        self.assertEqual(got["summary"], expected["summary"])
        for k in ("packing", "source", "scene_name", "time_s", "status", "samples"):
            self.assertEqual(got[k], expected[k], k)
        for name, x in (("radial_profile", "distance_from_wall_d"), ("axial_profile", "height_d")):
            e, g = expected[name], got[name]
            np.testing.assert_array_equal(g["x"], e[x])
            np.testing.assert_array_equal(g["solid_fraction"], np.array(e["solid_fraction"], dtype=float))
            np.testing.assert_array_equal(g["sparse"], e["sparse"])
        np.testing.assert_array_equal(got["coordination_histogram"], expected["coordination_histogram"])
        bins = expected["radial_order"]["bins"]
        np.testing.assert_array_equal(got["radial_order"]["p2_vertical"],
                                      np.array([b["p2_vertical"] for b in bins], dtype=float).reshape(-1, 3))
        # Per particle: the histogram counts them.
        per = got["per_particle"]
        self.assertEqual(len(per["coordination"]), expected["summary"]["particles"])
        np.testing.assert_array_equal(np.bincount(per["coordination"]), expected["coordination_histogram"])
        # The packing as a World: the same measures of the same state.
        world = cdem.World(cdem.Scene.from_file(packing))
        self.assertEqual(cdem.analyze(world, samples=4000)["summary"], expected["summary"])
        with self.assertRaisesRegex(cdem.Error, "the scene has no walls"):
            cdem.analyze(cdem.World(cdem.Scene.from_dict(drop_scene())))
        # At 0.02 s the grains are still falling: the analysis says so.
        state = got["summary"]["state"]
        self.assertFalse(got["summary"]["settled"])
        self.assertGreater(state["kinetic_energy_ratio"], state["energy_ratio_limit"])
        self.assertIn("not at rest", state["warning"])
        forces = got["normal_force_distribution"]
        if len(forces["density"]):
            self.assertAlmostEqual(float(np.sum(forces["density"])) * 0.1, 1.0, delta=1e-4)
        with self.assertRaises(TypeError):
            cdem.analyze(packing, sample=4000)  # misspelt: the options are named


class Namespace(unittest.TestCase):
    def test_the_namespace_and_the_type_stubs_name_the_same_things(self):
        import ast
        import inspect
        public = {n for n in dir(cdem) if not n.startswith("_")}
        self.assertEqual(public, set(cdem.__all__))  # no json, np or os
        stub = ast.parse(pathlib.Path(cdem.__file__).with_suffix(".pyi").read_text())
        top = {}
        for node in stub.body:
            if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
                top[node.name] = node
            elif isinstance(node, ast.AnnAssign):
                top[node.target.id] = node
        self.assertEqual(set(top), public)
        for cls in (cdem.Scene, cdem.World):
            declared = {n.name for n in top[cls.__name__].body if isinstance(n, ast.FunctionDef)} - {"__init__"}
            present = {n for n in dir(cls) if not n.startswith("_")}
            self.assertEqual(declared, present, cls.__name__)
        stubbed = [a.arg for a in top["analyze"].args.args + top["analyze"].args.kwonlyargs]
        self.assertEqual(stubbed, list(inspect.signature(cdem.analyze).parameters))


if __name__ == "__main__":
    unittest.main()
