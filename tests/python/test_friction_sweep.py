"""docs/papers/friction_sweep.py in its quick form: six runs of 30 grains for 0.25 s, two at
a time, measured and drawn. Run by ctest (Python.FrictionSweep), as test_cdem.py is."""
import csv
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest

SOURCE = pathlib.Path(__file__).resolve().parents[2]


class FrictionSweep(unittest.TestCase):
    def test_the_quick_sweep_tabulates_and_draws_every_friction(self):
        out = pathlib.Path(os.environ.get("CDEM_TEST_OUT") or tempfile.gettempdir()) / "friction_sweep"
        shutil.rmtree(out, ignore_errors=True)
        r = subprocess.run([sys.executable, str(SOURCE / "docs" / "papers" / "friction_sweep.py"),
                            "--end-time", "0.25", "--count", "50", "--samples", "2000", "--jobs", "2",
                            "--out", str(out)], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out / "friction_sweep.csv") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([row["mu"] for row in rows], ["0", "0.1", "0.2", "0.3", "0.5", "0.7"])
        for row in rows:
            self.assertEqual(row["status"], "end_time")
            self.assertAlmostEqual(float(row["t_s"]), 0.25, delta=1e-3)
            # Three of the five batches of 10 (at 0, 0.1 and 0.2 s); the first has landed.
            self.assertEqual(int(row["particles"]), 30)
            self.assertGreater(float(row["overall"]), 0.0)
        # Each run had its own friction: the grains on the bottom come to differ.
        self.assertGreater(len({row["z_wall"] for row in rows}), 1)
        self.assertGreater((out / "friction_sweep.png").stat().st_size, 1000)
        self.assertTrue((out / "mu_0.5" / "checkpoint.bin").exists())
        self.assertIn("friction_sweep.png", r.stdout)


if __name__ == "__main__":
    unittest.main()
