#!/usr/bin/python3
"""The half-window test (python/suspflow/stationarity.py) on synthetic run folders whose
halves are known by construction: a flat series is steady, a drift of many errors is not, a
run without a time series is said to have none, and the halves are the plain means of the
rows on each side of the window's middle.

    /usr/bin/python3 tests/python/test_stationarity.py
"""
import gzip
import json
import math
import os
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "python"))
from suspflow import analysis as sa  # noqa: E402
from suspflow import stationarity  # noqa: E402


def write_run(folder, kappa_rows, window=(1.0, 2.0), seed=1, compress=False, series=True):
    """A finished run: summary.json and timeseries.tsv with kappa at strain 0.00, 0.01, ..."""
    os.makedirs(folder)
    strains = [round(0.01 * k, 10) for k in range(len(kappa_rows))]
    inside = [v for s, v in zip(strains, kappa_rows) if window[0] <= s <= window[1]]
    summary = {"flow": "shear", "rate": 0.01, "phi": 0.54, "size_ratio": 1.0, "n_particles": 2000,
               "kappa": {"mean": sum(inside) / len(inside), "sem": 0.1}, "averaging_window": list(window),
               "strain": window[1]}
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f)
    with open(os.path.join(folder, "scene.toml"), "w") as f:
        f.write(f'[run]\nflow = "shear"\nrate = 0.01\n[particles.generator]\nphi = 0.54\nsize_ratio = 1.0\nn = 2000\nseed = {seed}\n')
    if not series:
        return
    text = "# synthetic\nstrain\tkappa\n" + "".join(f"{s:.2f}\t{v!r}\n" for s, v in zip(strains, kappa_rows))
    path = os.path.join(folder, "timeseries.tsv")
    if compress:
        with gzip.open(path + ".gz", "wt") as f:
            f.write(text)
    else:
        with open(path, "w") as f:
            f.write(text)


def noise(k, amplitude=1.0):
    """Deterministic zero-mean wiggle (no random generator needed)."""
    return amplitude * math.sin(2.3 * k) * math.cos(0.7 * k)


class HalfWindow(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()

    def point(self, *runs):
        for seed, rows in enumerate(runs, 1):
            write_run(os.path.join(self.tmp, f"seed{seed}"), rows, seed=seed)
        (p,) = sa.load_points([self.tmp])
        return p

    def test_the_halves_are_the_means_on_each_side_of_the_middle(self):
        rows = [float(k) for k in range(201)]            # kappa = 100 * strain
        p = self.point(rows)
        t = stationarity.half_window(p)
        # Window 1..2: rows 100..149 (strain < 1.5) and 150..200.
        self.assertAlmostEqual(t["first"], sum(range(100, 150)) / 50)
        self.assertAlmostEqual(t["second"], sum(range(150, 201)) / 51)
        self.assertEqual(t["runs"], 1)

    def test_a_flat_series_is_steady_and_a_drift_is_not(self):
        flat = [40 + noise(k) for k in range(201)]
        self.assertTrue(stationarity.half_window(self.point(flat, flat[::-1]))["steady"])
        tmp, self.tmp = self.tmp, tempfile.mkdtemp()
        drift = [40 - 0.2 * k + noise(k) for k in range(201)]   # 10 between the halves' means
        t = stationarity.half_window(self.point(drift, [x + 0.5 for x in drift]))
        self.assertFalse(t["steady"])
        self.assertIn("drifts", stationarity.verdict(t))
        self.tmp = tmp

    def test_compressed_series_are_read_and_missing_ones_are_said(self):
        write_run(os.path.join(self.tmp, "a"), [40 + noise(k) for k in range(201)], compress=True)
        (p,) = sa.load_points([self.tmp])
        self.assertEqual(stationarity.half_window(p)["runs"], 1)
        other = tempfile.mkdtemp()
        write_run(os.path.join(other, "b"), [40.0] * 201, series=False)
        (q,) = sa.load_points([other])
        self.assertEqual(stationarity.verdict(stationarity.half_window(q)), "no time series")

    def test_the_table_carries_the_verdict(self):
        drift = [40 - 0.2 * k + noise(k) for k in range(201)]
        p = self.point(drift, [x + 0.5 for x in drift])
        self.assertIn("| drifts (", sa.markdown_table([p]))


if __name__ == "__main__":
    unittest.main(verbosity=2)
