#!/usr/bin/python3
"""Tests of scripts/suspflow-analyze, scripts/suspflow_analysis.py and scripts/figures.py on
the synthetic run folders of tests/data/runs (see tests/data/make_fixture_runs.py).

    /usr/bin/python3 tests/python/test_analysis.py
"""
import csv
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPTS = os.path.join(ROOT, "scripts")
FIXTURE = os.path.join(ROOT, "tests", "data", "runs")
ANALYZE = os.path.join(SCRIPTS, "suspflow-analyze")
FIGURES = os.path.join(SCRIPTS, "figures.py")
sys.path.insert(0, SCRIPTS)
import suspflow_analysis as sa  # noqa: E402

ENV = dict(os.environ, MPLBACKEND="Agg")
EXPECTED_PNGS = {"kappa_vs_rate.png": (640, 480), "trouton_like_ratio.png": (640, 480),
                 "pressure_ratios_extension.png": (640, 480), "angle_vs_rate.png": (640, 480),
                 "gr_maps.png": (800, 700), "contact_angles_polar.png": (900, 480),
                 "contact_anisotropy.png": (900, 480)}


def run(*args):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=ENV, timeout=60)


def scene_value(path, key):
    """Independent of the module's TOML reader: the first 'key = value' line."""
    with open(path) as f:
        for line in f:
            if line.split("=")[0].strip() == key:
                return line.split("=", 1)[1].strip().strip('"')
    return None


def independent_points():
    """{(flow, size_ratio, rate): {"runs": [summary dicts], "failed": k}} straight from the files."""
    points = {}
    for folder, dirs, files in os.walk(FIXTURE):
        if "scene.toml" not in files:
            continue
        scene = os.path.join(folder, "scene.toml")
        key = (scene_value(scene, "flow"), float(scene_value(scene, "size_ratio")),
               round(float(scene_value(scene, "rate")), 12))
        entry = points.setdefault(key, {"runs": [], "failed": 0})
        if "summary.json" in files:
            with open(os.path.join(folder, "summary.json")) as f:
                entry["runs"].append(json.load(f))
        else:
            entry["failed"] += 1
    return points


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


class Analyze(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="suspflow_analysis_test_")
        cls.tsv, cls.json = os.path.join(cls.tmp, "table.tsv"), os.path.join(cls.tmp, "table.json")
        cls.result = run(ANALYZE, "--out", cls.tsv, "--json", cls.json, FIXTURE)
        with open(cls.tsv) as f:
            cls.rows = list(csv.DictReader(f, delimiter="\t"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def row(self, flow, ratio, rate):
        found = [r for r in self.rows if r["flow"] == flow and float(r["size_ratio"]) == ratio
                 and math.isclose(float(r["rate"]), rate)]
        self.assertEqual(len(found), 1, (flow, ratio, rate))
        return found[0]

    def test_runs_and_prints_a_table(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assertIn("| flow | phi | size_ratio | rate | N | kappa/eta0 (mean ± error) | M | failed |", self.result.stdout)
        self.assertEqual(len(self.result.stdout.strip().splitlines()), 2 + 7)

    def test_a_lone_run_has_one_error_bar_in_every_table(self):
        lone = [(k, e) for k, e in independent_points().items() if len(e["runs"]) == 1 and "kappa" in e["runs"][0]]
        self.assertTrue(lone, "the fixture has a point of one run")
        flows = run(ANALYZE, "--flows", FIXTURE).stdout
        for (flow, ratio, rate), entry in lone:
            kappa = entry["runs"][0]["kappa"]
            text = f"{kappa['mean']:.4g} ± {kappa['sem']:.2g}"
            self.assertIn(text, self.result.stdout, (flow, ratio, rate))
            self.assertIn(f"{kappa['mean']:.3g} ± {kappa['sem']:.2g}", flows, (flow, ratio, rate))

    def test_grouping_runs_and_failures(self):
        expected = independent_points()
        self.assertEqual(len(self.rows), len(expected))  # 2 flows x 3 rates, plus a2/a1 = 1
        for (flow, ratio, rate), entry in expected.items():
            row = self.row(flow, ratio, rate)
            self.assertEqual((row["phi"], row["n"]), ("0.54", "50"))
            self.assertEqual(int(row["runs"]), len(entry["runs"]))
            self.assertEqual(int(row["failed"]), entry["failed"])
        self.assertEqual(int(self.row("extension", 1.4, 0.02)["failed"]), 1)
        self.assertEqual(sum(int(r["failed"]) for r in self.rows), 1)

    def test_mean_std_sem_over_seeds(self):
        checked = 0
        for (flow, ratio, rate), entry in independent_points().items():
            row = self.row(flow, ratio, rate)
            for q in sa.QUANTITIES:
                values = [s[q]["mean"] for s in entry["runs"] if q in s]
                if not values:
                    self.assertEqual(row.get(f"{q}_mean", "n/a"), "n/a", (flow, rate, q))
                    continue
                m = len(values)
                mean = sum(values) / m
                self.assertAlmostEqual(float(row[f"{q}_mean"]), mean, delta=1e-8 * max(1, abs(mean)))
                if m == 1:   # a lone run: no spread; its error is its own block sem, in every tool
                    sem = next(s[q]["sem"] for s in entry["runs"] if q in s)
                    self.assertEqual(row[f"{q}_std"], "n/a")
                    if sem is None or (isinstance(sem, float) and math.isnan(sem)):
                        self.assertEqual(row[f"{q}_sem"], "n/a")
                    else:
                        self.assertAlmostEqual(float(row[f"{q}_sem"]), sem, delta=1e-8 * max(1, abs(sem)))
                    continue
                std = math.sqrt(sum((v - mean) ** 2 for v in values) / (m - 1))
                self.assertAlmostEqual(float(row[f"{q}_std"]), std, delta=1e-8 * max(1, std))
                self.assertAlmostEqual(float(row[f"{q}_sem"]), std / math.sqrt(m), delta=1e-8 * max(1, std))
                checked += 1
        self.assertGreater(checked, 50)

    def test_flow_specific_and_missing_quantities(self):
        self.assertEqual(self.row("extension", 1.4, 0.1)["eta_mean"], "n/a")
        self.assertNotEqual(self.row("extension", 1.4, 0.1)["eta_E_mean"], "n/a")
        self.assertEqual(self.row("shear", 1.4, 0.1)["eta_E_mean"], "n/a")
        self.assertEqual(self.row("shear", 1.0, 0.02)["order_mean"], "n/a")  # older summary format

    def test_flows_table_puts_shear_beside_extension_with_their_ratio(self):
        result = run(ANALYZE, "--flows", FIXTURE)
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = [l.split(" | ") for l in result.stdout.strip().splitlines()[2:]]
        by_point = {(float(c[1]), float(c[2])): c for c in ([x.strip("| ") for x in l] for l in lines)}
        points = independent_points()
        checked = 0
        for (flow, ratio, rate), entry in points.items():
            other = points.get(("extension", ratio, rate))
            if flow != "shear" or other is None:
                continue
            ks = [s["kappa"]["mean"] for s in entry["runs"]]
            ke = [s["kappa"]["mean"] for s in other["runs"]]
            mean = lambda v: sum(v) / len(v)
            spread = lambda v: math.sqrt(sum((x - mean(v)) ** 2 for x in v) / (len(v) - 1) / len(v))
            # the sem over seeds, not below the runs' mean block sem / sqrt(M)
            blocks = lambda p: mean([s["kappa"]["sem"] for s in p["runs"]]) / math.sqrt(len(p["runs"]))
            sem_s, sem_e = max(spread(ks), blocks(entry)), max(spread(ke), blocks(other))
            expected = mean(ke) / mean(ks)
            error = expected * math.hypot(sem_e / mean(ke), sem_s / mean(ks))
            cells = by_point[(ratio, rate)]
            self.assertEqual(cells[3], f"{len(ks)}, {len(ke)}")
            value, err = cells[6].split(" ± ")
            self.assertAlmostEqual(float(value), expected, places=3)
            self.assertAlmostEqual(float(err), error, delta=0.05 * error)   # printed to 2 digits
            checked += 1
        self.assertEqual(checked, 3)   # a2/a1 = 1.4 at rates 0.005, 0.02, 0.1
        self.assertEqual(by_point[(1.0, 0.02)][5], "–")   # shear only: no extension, no ratio

    def test_json_matches_tsv(self):
        with open(self.json) as f:
            table = json.load(f)
        self.assertEqual(len(table), len(self.rows))
        for entry, row in zip(table, self.rows):
            self.assertEqual(entry["runs"], int(row["runs"]))
            self.assertEqual(entry["failed"], int(row["failed"]))
            kappa = entry["quantities"]["kappa"]
            self.assertEqual(kappa["M"], entry["runs"])
            self.assertAlmostEqual(kappa["mean"], float(row["kappa_mean"]), places=6)


class BadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="suspflow_analysis_bad_")

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def bad_run(self, text):
        folder = os.path.join(self.tmp, "root", "shear_rate0.02_seed1")
        shutil.copytree(os.path.join(FIXTURE, "shear_rate0.02_seed1"), folder)
        path = os.path.join(folder, "summary.json")
        with open(path, "w") as f:
            f.write(text)
        return path

    def check_rejected(self, script, path, *args):
        result = run(script, *args)
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        self.assertIn(path, result.stderr)
        self.assertNotIn("Traceback", result.stderr)

    def test_corrupt_summary(self):
        path = self.bad_run('{"flow": "shear", "kappa": {"mean": 4')
        self.check_rejected(ANALYZE, path, os.path.join(self.tmp, "root"))
        self.check_rejected(FIGURES, path, "--out", os.path.join(self.tmp, "figs"), os.path.join(self.tmp, "root"))

    def test_summary_of_the_wrong_shape(self):
        path = self.bad_run('{"flow": "shear", "kappa": "big"}')
        self.check_rejected(ANALYZE, path, os.path.join(self.tmp, "root"))

    def test_missing_folder(self):
        missing = os.path.join(self.tmp, "no_such_runs")
        self.check_rejected(ANALYZE, missing, missing)


class Readers(unittest.TestCase):
    def test_microstructure_and_timeseries(self):
        folder = os.path.join(FIXTURE, "shear_rate0.1_seed1")
        meta, g = sa.read_pair_distribution(os.path.join(folder, "pair_distribution_lab.tsv"))
        self.assertEqual((meta["bin"], meta["range"], meta["slice"], meta["frames"]), (0.15, 3.0, 0.1, 40.0))
        self.assertEqual(g.shape, (40, 40))
        angles = sa.read_contact_angles(os.path.join(folder, "contact_angles.tsv"))
        self.assertEqual(len(angles["theta_deg"]), 72)
        self.assertTrue(-180 < min(angles["theta_deg"]) and max(angles["theta_deg"]) <= 180)
        series = sa.read_timeseries(os.path.join(folder, "timeseries.tsv"))
        self.assertIn("order", series)
        self.assertEqual(len(series["strain"]), len(series["kappa"]))

    def test_a_torn_last_line_is_dropped_with_a_warning_and_a_torn_middle_line_is_an_error(self):
        import io
        tmp = tempfile.mkdtemp(prefix="suspflow_torn_test_")
        try:
            path = os.path.join(tmp, "timeseries.tsv")
            with open(path, "w") as f:
                f.write("# header\nstrain\tkappa\n0\t1.5\n0.01\t1.6\n0.02\t1.")
            warn = io.StringIO()
            series = sa.read_timeseries(path, warn=warn)
            self.assertEqual(list(series["kappa"]), [1.5, 1.6])
            self.assertIn("torn last line", warn.getvalue())
            with open(path, "w") as f:
                f.write("strain\tkappa\n0\t1.5\n0.01\n0.02\t1.7\n")
            with self.assertRaises(sa.AnalysisError):
                sa.read_timeseries(path, warn=io.StringIO())
        finally:
            shutil.rmtree(tmp)


class Figures(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="suspflow_figures_test_")

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def test_all_seven_figures(self):
        result = run(FIGURES, "--out", self.tmp, FIXTURE)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        for name, size in EXPECTED_PNGS.items():
            path = os.path.join(self.tmp, name)
            self.assertTrue(os.path.exists(path), name)
            self.assertEqual(png_size(path), size, name)

    def test_flow_curve_from_stress_controlled_runs(self):
        # Three held stresses, two seeds at the middle one; the rate falls from the first to the
        # second while the stress doubles (an S-shaped curve).
        runs = os.path.join(self.tmp, "runs")
        for k, (stress, seed, rate, kappa) in enumerate([(0.05, 1, 0.02, 94.0), (0.1, 1, 0.012, 314.0),
                                                         (0.1, 2, 0.013, 290.0), (0.4, 1, 0.03, 503.0)]):
            folder = os.path.join(runs, f"stress{stress}_seed{seed}")
            os.makedirs(folder)
            with open(os.path.join(folder, "summary.json"), "w") as f:
                json.dump({"flow": "shear", "rate": rate, "control": "stress", "stress": stress, "rate_sem": 0.001,
                           "n_particles": 250, "phi": 0.56, "size_ratio": 1.0, "strain": 3,
                           "kappa": {"mean": kappa, "sem": 5.0}}, f)
            with open(os.path.join(folder, "scene.toml"), "w") as f:
                f.write(f'[run]\nflow = "shear"\ncontrol = "stress"\nstress = {stress}\n'
                        f'[particles.generator]\nn = 250\nphi = 0.56\nseed = {seed}\n')
        result = run(FIGURES, "--out", self.tmp, runs)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertIn("flow_curve.png", result.stdout)
        self.assertEqual(png_size(os.path.join(self.tmp, "flow_curve.png")), (1100, 480))

    def test_sizes_side_by_side_are_series_of_their_own(self):
        import figures as sf  # scripts/figures.py, the package's module
        points = [sa.Point((flow, 0.54, 1.0, rate, n)) for flow in ("shear", "extension")
                  for rate in (0.01, 0.05) for n in (500, 2000)]
        series = sf.series_of(points)
        self.assertEqual(sorted(series), [(0.54, 1.0, 500), (0.54, 1.0, 2000)])
        self.assertIn("N = 2000", sf.series_label((0.54, 1.0, 2000)))
        self.assertEqual(sum(sf.in_series(p, (0.54, 1.0, 2000)) for p in points), 4)
        one_size = [p for p in points if p.n == 500]
        self.assertEqual(list(sf.series_of(one_size)), [(0.54, 1.0)])
        self.assertNotIn("N =", sf.series_label((0.54, 1.0)))

    def test_missing_data_are_skipped(self):
        # One shear run without microstructure files: no ratio, no extension, no maps.
        result = run(FIGURES, "--out", self.tmp, os.path.join(FIXTURE, "ratio1.0"))
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        for name in ("trouton_like_ratio", "pressure_ratios_extension", "gr_maps", "contact_angles_polar",
                     "contact_anisotropy"):
            self.assertIn(f"skipped {name}", result.stdout)
            self.assertFalse(os.path.exists(os.path.join(self.tmp, name + ".png")))
        self.assertEqual(png_size(os.path.join(self.tmp, "kappa_vs_rate.png")), (640, 480))


if __name__ == "__main__":
    unittest.main(verbosity=2)
