#!/usr/bin/python3
"""Tests of scripts/suspflow_claims.py (suspflow-analyze --claims) on constructed run folders
whose every figure is known in closed form.

    /usr/bin/python3 tests/python/test_claims.py
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPTS = os.path.join(ROOT, "scripts")
sys.path.insert(0, SCRIPTS)
import suspflow_analysis as sa  # noqa: E402
import suspflow_claims as sc  # noqa: E402

RATES = [0.002, 0.01, 0.05, 0.1]
KAPPA_SHEAR = [40.0, 30.0, 50.0, 80.0]   # the minimum at 0.01
Z = [0.0, 0.0, 0.5, 2.0]                 # the network from 0.05
EXT_OVER_SHEAR = 1.3
KAPPA_OVER_P = 0.6
ANGLE = {"shear": -1.0, "extension": 0.0}
ORDER = {"shear": [0.5, 0.5, 0.2, 0.2], "extension": [0.1, 0.1, 0.1, 0.1]}   # layered below thickening
G_C = {"level": 0.2, "amplitude": 0.6, "axis_deg": 90.0}   # g_c = level (1 + amplitude cos 2(theta - axis))


def write_run(top, flow, rate_index, seed):
    """Seeds 1 and 2 sit at mean - 1 and mean + 1 (kappa scaled with the flow): std sqrt(2), sem 1."""
    rate = RATES[rate_index]
    folder = os.path.join(top, f"{flow}_rate{rate}_seed{seed}")
    os.makedirs(folder)
    offset = -1.0 if seed == 1 else 1.0
    scale = EXT_OVER_SHEAR if flow == "extension" else 1.0
    kappa = scale * (KAPPA_SHEAR[rate_index] + offset)
    summary = {"flow": flow, "rate": rate, "n_particles": 500, "strain": 10,
               "kappa": {"mean": kappa, "sem": 0.5},
               "pressure": {"mean": kappa / KAPPA_OVER_P, "sem": 0.5},
               "angle": {"mean": ANGLE[flow] + 0.5 * offset, "sem": 0.2},
               "contacts_per_particle": {"mean": Z[rate_index], "sem": 0.01},
               "order": {"mean": ORDER[flow][rate_index] + 0.01 * offset, "sem": 0.005}}
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f)
    with open(os.path.join(folder, "scene.toml"), "w") as f:
        f.write(f'[run]\nflow = "{flow}"\nrate = {rate}\nstrain = 10.0\n\n'
                f"[particles.generator]\nn = 500\nphi = 0.54\nsize_ratio = 1.0\nseed = {seed}\n")
    with open(os.path.join(folder, "contact_angles.tsv"), "w") as f:
        f.write("# constructed\ntheta_deg\tg_c\tcount\n")
        for k in range(72):
            theta = -177.5 + 5.0 * k
            g = G_C["level"] * (1 + G_C["amplitude"] * math.cos(2 * math.radians(theta - G_C["axis_deg"])))
            f.write(f"{theta}\t{g:.12g}\t1\n")


class Claims(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="suspflow_claims_test_")
        for flow in ("shear", "extension"):
            for i in range(len(RATES)):
                for seed in (1, 2):
                    write_run(cls.tmp, flow, i, seed)
        cls.points = sa.load_points([cls.tmp])
        cls.group = sc.groups(cls.points)[(0.54, 1.0, 500)]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def test_thickening_finds_the_minimum_the_rise_and_the_network_onset(self):
        t = sc.thickening(self.group["shear"])
        self.assertEqual(t["min_rate"], 0.01)
        self.assertAlmostEqual(t["min"][0], 30.0)
        self.assertAlmostEqual(t["min"][1], 1.0)           # sem over the two seeds
        self.assertAlmostEqual(t["rise"], 80.0 / 30.0)
        self.assertAlmostEqual(t["z"], 50.0 / math.sqrt(2))
        self.assertEqual(t["onset"], 0.05)

    def test_flow_ratio_below_and_above_thickening(self):
        below = sc.ratio_points(self.group["shear"], self.group["extension"], True)
        above = sc.ratio_points(self.group["shear"], self.group["extension"], False)
        self.assertEqual([r for r, _, _ in below], [0.002, 0.01])
        self.assertEqual([r for r, _, _ in above], [0.05, 0.1])
        for (_, ratio, err), k in zip(below, KAPPA_SHEAR):
            self.assertAlmostEqual(ratio, EXT_OVER_SHEAR)
            self.assertAlmostEqual(err, EXT_OVER_SHEAR * math.sqrt(2) / k)   # sems 1 and 1.3
        m, e = sc.weighted_mean([r for _, r, _ in below], [x for _, _, x in below])
        self.assertAlmostEqual(m, EXT_OVER_SHEAR)
        w = [(k / (EXT_OVER_SHEAR * math.sqrt(2))) ** 2 for k in KAPPA_SHEAR[:2]]
        self.assertAlmostEqual(e, 1 / math.sqrt(sum(w)))

    def test_a_spread_over_seeds_below_the_block_errors_is_not_trusted(self):
        point = sa.Point(("shear", 0.54, 1.0, 0.01, 500))
        for seed, kappa in ((1, 40.0), (2, 40.02)):   # seeds agree far better than their block sems say
            point.runs.append(sa.Run(f"r{seed}", {"flow": "shear", "rate": 0.01, "n_particles": 500,
                                                   "kappa": {"mean": kappa, "sem": 2.0}}, {"seed": seed}))
        point.compute()
        self.assertAlmostEqual(point.stats["kappa"]["sem"], 0.01)
        self.assertAlmostEqual(sc.sem(point, "kappa"), 2.0 / math.sqrt(2))

    def test_weighted_mean_without_errors_is_the_plain_mean(self):
        m, e = sc.weighted_mean([1.0, 2.0, 6.0], [math.nan, 1.0, 1.0])
        self.assertAlmostEqual(m, 3.0)
        self.assertTrue(math.isnan(e))

    def test_second_harmonic_of_g_c_gives_its_amplitude_axis_and_integral(self):
        a = sc.contact_anisotropy(self.group["extension"][0])
        self.assertAlmostEqual(a["near"], 2 * math.pi * G_C["level"], places=9)
        self.assertAlmostEqual(a["anisotropy"], G_C["amplitude"] / 2, places=9)
        self.assertAlmostEqual(a["axis"], G_C["axis_deg"], places=6)

    def test_report_through_the_command_line(self):
        out = subprocess.run([sys.executable, os.path.join(SCRIPTS, "suspflow-analyze"), "--claims", self.tmp],
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        text = out.stdout
        for heading in ("Thickening", "Flow-type dependence", "Reorientation angle", "eps_dot kappa / p",
                        "chains to network"):
            self.assertIn(heading, text)
        self.assertIn("| 1.300 ± ", text)                                # the weighted ratio below thickening
        # four points of -1 ± 0.5 (the sem over two seeds at -1.5 and -0.5): -1 ± 0.25
        self.assertIn("| phi 0.54, a2/a1 1, N 500 | shear | -1.00 ± 0.25 | -4.0 |", text)
        self.assertIn("| 0.6–0.6 | 0.6–0.6 | 1 |", text)
        self.assertIn("| phi 0.54, a2/a1 1, N 500 | below thickening | 0.500 ± 0.0071 | 0.100 ± 0.0071 |", text)
        self.assertIn("| phi 0.54, a2/a1 1, N 500 | above thickening | 0.200 ± 0.0071 | 0.100 ± 0.0071 |", text)
        self.assertIn("| 0.30 | 90 |", text)

    def test_refresh_rewrites_only_the_generated_blocks_and_check_tells_when_a_page_is_stale(self):
        refresh = os.path.join(SCRIPTS, "refresh_results.py")
        page = os.path.join(self.tmp, "page.md")
        prose = "Prose before, kept.\n"
        with open(page, "w") as f:
            f.write(prose + "<!-- generated: count -->\nold\n<!-- end generated -->\nbetween\n"
                    "<!-- generated: flows -->\n<!-- end generated -->\nafter\n")
        call = lambda *a: subprocess.run([sys.executable, refresh, *a], capture_output=True, text=True, timeout=60)
        self.assertEqual(call("--check", page, self.tmp).returncode, 1)
        self.assertEqual(call(page, self.tmp).returncode, 0)
        with open(page) as f:
            text = f.read()
        self.assertTrue(text.startswith(prose))
        self.assertIn("<!-- generated: count -->\n16 runs archived (seed 1: 8, seed 2: 8).\n<!-- end generated -->\nbetween", text)
        self.assertIn("| 0.54 | 1 | 0.002 | 2, 2 |", text)                    # the flows table
        self.assertTrue(text.endswith("<!-- end generated -->\nafter\n"))
        self.assertEqual(call("--check", page, self.tmp).returncode, 0)      # idempotent
        with open(page, "a") as f:
            f.write("<!-- generated: nonsense -->\n<!-- end generated -->\n")
        r = call(page, self.tmp)
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown generated block 'nonsense'", r.stderr)
        with open(page) as f:
            self.assertEqual(f.read(), text + "<!-- generated: nonsense -->\n<!-- end generated -->\n")   # untouched

    def test_a_block_names_its_own_archives_and_against_puts_a_reference_beside_the_study(self):
        refresh = os.path.join(SCRIPTS, "refresh_results.py")
        folder = tempfile.mkdtemp(prefix="suspflow_against_")
        try:
            for flow in ("shear", "extension"):   # the reference: seed 1 alone (kappa - 1, block sem 0.5)
                write_run(os.path.join(folder, "reference"), flow, 0, 1)
            page = os.path.join(folder, "page.md")
            block = f"<!-- generated: against {self.tmp} reference -->\n<!-- end generated -->\n"
            with open(page, "w") as f:
                f.write(block + "<!-- generated: count reference -->\n<!-- end generated -->\n")
            call = lambda *a: subprocess.run([sys.executable, refresh, *a], capture_output=True, text=True, timeout=60)
            r = call(page)   # no archive on the command line: each block reads its own
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(page) as f:
                text = f.read()
            # study: kappa 40 and 52 over two seeds (std sqrt 2 and 1.3 sqrt 2, sems 1 and 1.3), so
            # the ratio 1.30 ± 1.3 hypot(1.3/52, 1/40) = 0.046; reference: one run each, 39 and 50.7
            # ± 0.5, ratio ± 1.3 hypot(0.5/50.7, 0.5/39) = 0.021; eps kappa/p 0.6 by construction.
            self.assertIn("| 0.54 | 1 | 0.002 | 2, 2 | 40 ± 1.4 | 52 ± 1.8 | 1.30 ± 0.05 | 0 ± 0 | 0 ± 0 "
                          "| -1.00 ± 0.71 | 0.00 ± 0.71 | 0.60 | 39 ± 0.5, 50.7 ± 0.5, 1.30 ± 0.02 |", text)
            self.assertIn("| 0.54 | 1 | 0.1 | 2, 2 | 80 ± 1.4 | ", text)
            self.assertTrue(text.rstrip().endswith("| – |\n<!-- end generated -->\n"
                                                   "<!-- generated: count reference -->\n"
                                                   "2 runs archived (seed 1: 2).\n<!-- end generated -->"), text)
            self.assertEqual(call("--check", page).returncode, 0)
            with open(page, "w") as f:
                f.write("<!-- generated: against reference -->\n<!-- end generated -->\n")
            r = call(page)
            self.assertEqual(r.returncode, 2)
            self.assertIn("generated block 'against' names 1 archives; it takes two", r.stderr)
            with open(page, "w") as f:
                f.write("<!-- generated: flows -->\n<!-- end generated -->\n")
            r = call(page)
            self.assertEqual(r.returncode, 2)
            self.assertIn("generated block 'flows' names no archive, and none is given", r.stderr)
        finally:
            shutil.rmtree(folder)

    def test_the_network_threshold_moves_points_between_the_regimes(self):
        # Z is 0, 0, 0.5, 2 over the rates: from Z >= 1 only the top rate is above thickening
        above = sc.ratio_points(self.group["shear"], self.group["extension"], False, network_z=1.0)
        below = sc.ratio_points(self.group["shear"], self.group["extension"], True, network_z=1.0)
        self.assertEqual([r for r, _, _ in above], [0.1])
        self.assertEqual([r for r, _, _ in below], [0.002, 0.01, 0.05])
        self.assertEqual(sc.thickening(self.group["shear"], network_z=1.0)["onset"], 0.1)
        analyze = lambda *a: subprocess.run([sys.executable, os.path.join(SCRIPTS, "suspflow-analyze"), *a],
                                            capture_output=True, text=True, timeout=60)
        out = analyze("--claims", "--network-z", "1", self.tmp)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("Network: Z >= 1.", out.stdout)
        self.assertIn("| below thickening | 0.002, 0.01, 0.05 | 1.300, 1.300, 1.300 |", out.stdout)
        self.assertIn("| above thickening | 0.1 | 1.300 |", out.stdout)
        for bad, line in ((["--claims", "--network-z", "0"], "--network-z 0 is out of range; expected 0 < Z < inf"),
                          (["--flows", "--network-z", "1"], "--network-z is for --claims")):
            r = analyze(*bad, self.tmp)
            self.assertEqual(r.returncode, 2)
            self.assertIn(line, r.stderr)
        # the same through a results page's block, and a bad option named
        refresh = os.path.join(SCRIPTS, "refresh_results.py")
        call = lambda *a: subprocess.run([sys.executable, refresh, *a], capture_output=True, text=True, timeout=60)
        page = os.path.join(self.tmp, "threshold.md")
        with open(page, "w") as f:
            f.write(f"<!-- generated: claims network_z=1 {self.tmp} -->\n<!-- end generated -->\n")
        self.assertEqual(call(page).returncode, 0)
        with open(page) as f:
            text = f.read()
        self.assertIn("Network: Z >= 1.", text)
        self.assertIn("#### Flow-type dependence", text)
        self.assertIn("| above thickening | 0.1 | 1.300 |", text)
        for marker, line in (("claims network_z=0", "network_z=0 is out of range; expected 0 < network_z < inf"),
                             ("claims depth=2", "generated block 'claims' has no option 'depth' (known: network_z)"),
                             ("flows network_z=1", "generated block 'flows' has no option 'network_z' (known: none)")):
            with open(page, "w") as f:
                f.write(f"<!-- generated: {marker} {self.tmp} -->\nkept\n<!-- end generated -->\n")
            r = call(page)
            self.assertEqual(r.returncode, 2)
            self.assertIn(line, r.stderr)
            with open(page) as f:
                self.assertIn("\nkept\n", f.read())
        os.remove(page)

    def test_the_flow_type_table_orders_points_by_beta3_and_names_its_ends(self):
        points = {}
        for flow, beta3, kappa in (("shear", None, 30.0), ("mixed", 0.5, 40.0), ("extension", None, 50.0),
                                   ("mixed", 0.25, 45.0)):
            for seed, offset in ((1, -1.0), (2, 1.0)):
                summary = {"flow": flow, "rate": 0.05, "n_particles": 500, "kappa": {"mean": kappa + offset, "sem": 0.5},
                           "lambda3": {"mean": 2.0 * offset, "sem": 0.1}, "contacts_per_particle": {"mean": 3.0, "sem": 0.0}}
                if beta3 is not None:
                    summary["beta3"] = beta3
                run = sa.Run(f"r{seed}", summary, {"seed": seed, "phi": 0.54, "size_ratio": 1.0})
                points.setdefault(run.key, sa.Point(run.key)).runs.append(run)
        for p in points.values():
            p.compute()
        rows = sa.flow_type_table(list(points.values())).splitlines()[2:]
        self.assertEqual([r.split(" | ")[3] for r in rows], ["0 (extension)", "0.25", "0.5", "1 (shear)"])
        # kappa over two seeds at kappa -+ 1: std sqrt 2; lambda3 at -+ 2: 0 ± 2.8; no pressure: "–"
        self.assertEqual(rows[2], "| 0.54 | 1 | 0.05 | 0.5 | 2 | 40 ± 1.4 | – | 0 ± 2.8 | – | – | 3 ± 0 | – |")
        # thousands print as whole numbers, not exponents (a thickened pressure: 1170 ± 193)
        self.assertEqual((sa._g(1170.4, ".3g"), sa._g(193.2, ".2g"), sa._g(2.5e6, ".3g")), ("1170", "193", "2.5e+06"))

    def test_a_corrupt_contact_table_is_named(self):
        bad = tempfile.mkdtemp(prefix="suspflow_claims_bad_")
        try:
            write_run(bad, "shear", 0, 1)
            path = os.path.join(bad, "shear_rate0.002_seed1", "contact_angles.tsv")
            with open(path, "w") as f:
                f.write("theta\tcount\n1\t2\n")
            out = subprocess.run([sys.executable, os.path.join(SCRIPTS, "suspflow-analyze"), "--claims", bad],
                                 capture_output=True, text=True, timeout=60)
            self.assertEqual(out.returncode, 2)
            self.assertIn(path, out.stderr)
        finally:
            shutil.rmtree(bad)


if __name__ == "__main__":
    unittest.main()
