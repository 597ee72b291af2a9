#!/usr/bin/python3
"""Tests of scripts/suspflow-campaign: campaign files, expand (manifest, axes, log ranges,
validation that leaves nothing written), local runs with GNU parallel (skip finished,
a failing run listed with its log, interrupt and resume from the checkpoint), the Slurm
array script, and aggregate. Real runs of N = 50 at strain 0.1 (about 30 s on 2 cores).

    SUSPFLOW_BIN=build/apps /usr/bin/python3 tests/python/test_campaign.py
"""
import csv
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPTS = os.path.join(ROOT, "scripts")
CAMPAIGN = os.path.join(SCRIPTS, "suspflow-campaign")
BASE = os.path.join(ROOT, "scenes", "default.toml")
sys.path.insert(0, SCRIPTS)
import campaign_local  # noqa: E402
import campaign_spec as spec  # noqa: E402

ENV = dict(os.environ, MPLBACKEND="Agg", SUSPFLOW_BIN=os.environ.get("SUSPFLOW_BIN", os.path.join(ROOT, "build", "apps")))
SMALL = """
[campaign]
root = "{root}"
base = "{base}"
[scene]
run.strain = {strain}
particles.generator.n = 50
particles.generator.aspect = [1, 1, 1]
output.transient = {transient}
output.snapshot_interval = 0
output.checkpoint_interval = 0.1
"""
# 8 good runs, and one that stops with a numerical failure (exit 4) at its first contact.
SWEEP = SMALL + """
[axes]
flow = ["shear", "extension"]
rate = {{ log = [0.01, 0.04], count = 2 }}
seed = {{ range = [1, 2] }}
[[group]]
phi = [0.54]
[[group]]
phi = [0.5]
flow = ["shear"]
rate = [0.04]
seed = [1]
numerics.max_overlap = [1e-6]
"""
FAILING = "phi0.5_shear_rate0.04_max_overlap1e-06_seed1"


def campaign(*args, timeout=300):
    return subprocess.run([CAMPAIGN, *args], capture_output=True, text=True, env=ENV, timeout=timeout)


def write(folder, name, text):
    path = os.path.join(folder, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def stop_at_first_checkpoint(root, rid):
    """`run` the campaign and stop it (SIGTERM) once run rid has written a checkpoint; returns
    (the finished process, its stdout)."""
    checkpoint = os.path.join(root, "runs", rid, "checkpoint.bin")
    proc = subprocess.Popen([CAMPAIGN, "run", root], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=ENV)
    deadline = time.time() + 60
    while not os.path.exists(checkpoint) and time.time() < deadline:
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=60)
    return proc, out


def small_campaign(folder, name, root, axes, strain=0.1, transient=0.05):
    """Writes the small campaign with these [axes] lines into folder/name; returns its path."""
    text = SMALL.format(root=root, base=BASE, strain=strain, transient=transient) + "[axes]\n" + axes
    return write(folder, name, text)


def manifest(root):
    with open(os.path.join(root, "manifest.tsv")) as f:
        return list(csv.DictReader(f, delimiter="\t"))


def joblog_ids(root):
    with open(os.path.join(root, "joblog.tsv")) as f:
        return [line.rstrip("\n").split(" ")[-1] for line in list(f)[1:]]


class Axes(unittest.TestCase):
    def test_log_range_is_geometric_and_rounded_to_three_digits(self):
        values = spec.axis_values({"log": [0.002, 0.1], "count": 6}, "t")
        self.assertEqual(values, [0.002, 0.00437, 0.00956, 0.0209, 0.0457, 0.1])
        ratios = [b / a for a, b in zip(values, values[1:])]
        for r in ratios:
            self.assertAlmostEqual(r, (0.1 / 0.002) ** 0.2, delta=0.01)

    def test_integer_range_is_inclusive_and_linear_spacing_is_even(self):
        self.assertEqual(spec.axis_values({"range": [1, 7], "step": 3}, "t"), [1, 4, 7])
        self.assertEqual(spec.axis_values({"linear": [0.5, 0.56], "count": 4}, "t"), [0.5, 0.52, 0.54, 0.56])

    def test_bad_axes_name_the_key(self):
        cases = [({"log": [0, 1], "count": 3}, "0 < first < last"), ({"log": [1, 2]}, "count"),
                 ({"range": [3, 1]}, "first <= last"), ([], "at least one value"), ([1, 1], "repeated"),
                 ({"lin": [1, 2]}, "exactly one of")]
        for axis, message in cases:
            with self.assertRaises(spec.CampaignError) as e:
                spec.axis_values(axis, "c.toml: axes.rate")
            self.assertIn("axes.rate", str(e.exception))
            self.assertIn(message, str(e.exception))

    def test_ids_are_readable_and_ordered(self):
        values = {"run.rate": 0.01, "particles.generator.seed": 3, "run.flow": "shear",
                  "particles.generator.size_ratio": 1.4, "particles.generator.phi": 0.54, "physics.mu": 0.5}
        self.assertEqual(spec.run_id(values), "phi0.54_ratio1.4_shear_rate0.01_mu0.5_seed3")

    def test_groups_are_a_union_of_products(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = write(tmp, "c.toml", SWEEP.format(root=tmp, base=BASE, strain=0.1, transient=0.05))
            c = spec.load_campaign(path)
            self.assertEqual(len(c.runs), 9)
            self.assertEqual(len({r.id for r in c.runs}), 9)
            bad = next(r for r in c.runs if r.id == FAILING)
            self.assertEqual(dict(bad.keys)["numerics.max_overlap"], 1e-6)
            self.assertEqual(bad.keys[-1], ("numerics.threads", 1))
            self.assertEqual(dict(bad.keys)["particles.generator.n"], 50)
            self.assertEqual((bad.flow, bad.base), ("shear", BASE))
            self.assertIn("numerics.max_overlap=1e-06", bad.sets())
            self.assertNotIn("numerics.max_overlap", dict(next(r for r in c.runs if r.id != FAILING).keys))

    def test_values_are_written_as_toml_for_the_apps_set(self):
        import tomllib
        for value in (0.0437, 3, True, "auto", 'a "b"', [5, 5, 2], 1e-6):
            self.assertEqual(tomllib.loads("k = " + spec._toml_value(value))["k"], value)


class Expand(unittest.TestCase):
    def test_an_invalid_scene_leaves_nothing_written(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = os.path.join(tmp, "out")
            r = campaign("expand", small_campaign(tmp, "bad.toml", root, "flow = [\"shear\"]\nrate = [0.02]\nphi = [0.5, 0.8]\n"))
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("1 of 2 expanded scenes are invalid; nothing written", r.stderr)
            self.assertRegex(r.stderr, r"phi0.8_shear_rate0.02: suspflow-shear: \S*bad.toml:\d+: "
                                       r"particles.generator.phi = 0.8 is out of range")
            self.assertFalse(os.path.exists(root))

    def test_a_bad_key_is_told_against_the_line_of_the_campaign_file_that_set_it(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = small_campaign(tmp, "typo.toml", tmp + "/out",
                                  "flow = [\"shear\", \"extension\"]\nphysics.frction = [0.5]\n")
            line = next(n for n, text in enumerate(open(path), start=1) if text.startswith("physics.frction"))
            r = campaign("expand", path)
            self.assertEqual(r.returncode, 2, r.stderr)
            for app in ("suspflow-shear", "suspflow-extension"):
                self.assertRegex(r.stderr, rf"{app}: \S*typo.toml:{line}: unknown key physics.frction")
            # A key of the base scene is told against the base scene.
            base = write(tmp, "base.toml", open(BASE).read().replace("[output]", "[output]\nintervall = 0.01", 1))
            line = next(n for n, text in enumerate(open(base), start=1) if text.startswith("intervall"))
            path = write(tmp, "fromb.toml", open(path).read().replace(BASE, base).replace("physics.frction = [0.5]\n", ""))
            r = campaign("expand", path)
            self.assertRegex(r.stderr, rf": \S*base.toml:{line}: unknown key output.intervall")

    def test_a_flow_that_is_not_a_flow_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            r = campaign("expand", small_campaign(tmp, "bad.toml", tmp + "/out", "flow = [\"shaer\"]\n"))
            self.assertEqual(r.returncode, 2)
            self.assertIn("axes.flow: 'shaer' is not a flow", r.stderr)


class ScenesAreTheAppsResolution(unittest.TestCase):
    """Every expanded scene is the scene the app makes of the base with the same keys as --set
    (printed by its --resolve), and resolving it again changes nothing (the run reads it)."""

    def resolve(self, app, *args):
        r = subprocess.run([os.path.join(ENV["SUSPFLOW_BIN"], app), "--resolve", *args],
                           capture_output=True, text=True, env=ENV, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        return [line for line in r.stdout.splitlines() if not line.startswith("#")]

    def test_every_expanded_scene_is_the_apps_scene_of_the_base_and_the_same_keys(self):
        with tempfile.TemporaryDirectory() as tmp:
            config = write(tmp, "conf.txt", "4 4 4\n0 0 0 1\n2 2 2 1\n")
            root = f"{tmp}/out"
            text = f"""[campaign]
root = "{root}"
base = "{BASE}"
[scene]
run.strain = 0.5
physics.mu = 0.5
output.dir = "{tmp}/run"
[axes]
flow = ["shear", "extension"]
rate = [0.01, 0.05]
[[group]]
phi = [0.5]
size_ratio = [1.4]
numerics.solver = ["pcg"]
[[group]]
particles.config = ["{config}"]
physics.kn = [2e4]
physics.mu_static = [0.8]
"""
            r = campaign("expand", write(tmp, "c.toml", text))
            self.assertEqual(r.returncode, 0, r.stderr)
            rows = manifest(root)
            self.assertEqual(len(rows), 8)   # 2 flows x 2 rates x 2 groups
            for row in rows:
                with self.subTest(run=row["id"]):
                    app = f"suspflow-{row['run.flow']}"
                    keys = {"run.strain": "0.5", "physics.mu": "0.5"}
                    for k in ("run.flow", "run.rate", "particles.generator.phi", "particles.generator.size_ratio",
                              "numerics.solver", "particles.config", "physics.kn", "physics.mu_static"):
                        if row[k] != "-":
                            keys[k] = row[k]
                    keys["numerics.threads"] = "1"
                    keys["output.dir"] = f'"{root}/runs/{row["id"]}"'
                    sets = [a for k, v in keys.items() for a in ("--set", f"{k}={v}")]
                    expanded = os.path.join(root, row["scene"])
                    with open(expanded) as f:
                        mine = [line for line in f.read().splitlines() if not line.startswith("#")]
                    self.assertEqual(mine, self.resolve(app, BASE, *sets))
                    self.assertEqual(mine, self.resolve(app, expanded))


class LocalCampaign(unittest.TestCase):
    """One campaign, run here: expand, run (one failure), rerun (skips), aggregate."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="suspflow_campaign_test_")
        cls.root = os.path.join(cls.tmp, "sweep")
        path = cls.path = write(cls.tmp, "sweep.toml", SWEEP.format(root=cls.root, base=BASE, strain=0.1, transient=0.05))
        cls.expand = campaign("expand", path)
        cls.first = campaign("run", cls.root, "--jobs", "2")
        cls.mtimes = {row["id"]: os.path.getmtime(os.path.join(cls.root, row["run_dir"], "summary.json"))
                      for row in manifest(cls.root) if row["id"] != FAILING}
        cls.second = campaign("run", cls.root, "--jobs", "2")
        cls.status = campaign("status", cls.root)
        cls.aggregate = campaign("aggregate", cls.root)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_manifest_lists_every_run_with_its_scene_and_folder(self):
        self.assertEqual(self.expand.returncode, 0, self.expand.stderr)
        rows = manifest(self.root)
        self.assertEqual(len(rows), 9)
        for row in rows:
            self.assertTrue(os.path.isfile(os.path.join(self.root, row["scene"])))
            self.assertTrue(os.path.isdir(os.path.join(self.root, row["run_dir"])))
        rates = sorted({float(r["run.rate"]) for r in rows})
        self.assertEqual(rates, [0.01, 0.04])
        self.assertEqual(rows[0]["numerics.max_overlap"], "-")

    def test_a_failure_is_listed_with_its_log_and_does_not_stop_the_others(self):
        self.assertEqual(self.first.returncode, 1)
        log = os.path.join(self.root, "logs", f"{FAILING}.log")
        self.assertIn(f"failed: {FAILING}: numerical failure; log {log}", self.first.stdout)
        with open(log) as f:
            self.assertIn("exceeds numerics.max_overlap", f.read())
        self.assertEqual(len(self.mtimes), 8)  # every other run has its summary
        self.assertRegex(self.first.stderr, r"campaign: 8/9 done, 1 failed, 0 interrupted, 0 running, 0 to go")

    def test_a_second_run_skips_finished_and_failed_runs(self):
        self.assertIn("8 complete, 0 to run", self.second.stderr)
        self.assertIn("1 failed earlier", self.second.stderr)
        for row in manifest(self.root):
            if row["id"] != FAILING:
                path = os.path.join(self.root, row["run_dir"], "summary.json")
                self.assertEqual(os.path.getmtime(path), self.mtimes[row["id"]])
        self.assertEqual(self.status.returncode, 1)
        self.assertIn("9 runs: 8 complete, 1 failed", self.status.stdout)

    def test_aggregate_makes_the_table_and_the_figures(self):
        self.assertEqual(self.aggregate.returncode, 0, self.aggregate.stderr)
        out = os.path.join(self.root, "aggregate")
        with open(os.path.join(out, "table.tsv")) as f:
            rows = list(csv.DictReader(f, delimiter="\t"))
        # 4 points of the first group (2 seeds each), the failing point with its max_overlap split.
        self.assertEqual(len(rows), 5)
        for q in ("kappa", "lambda0", "lambda3", "angle", "pressure", "contacts_per_particle"):
            for s in ("mean", "std", "sem"):
                self.assertIn(f"{q}_{s}", rows[0])
        good = [r for r in rows if r["numerics.max_overlap"] == "-"]
        self.assertEqual(sorted(int(r["runs"]) for r in good), [2, 2, 2, 2])
        bad = next(r for r in rows if r["numerics.max_overlap"] == "1e-06")
        self.assertEqual((bad["runs"], bad["failed"]), ("0", "1"))
        for r in good:  # sem = std / sqrt(M), from the runs' own summaries
            self.assertAlmostEqual(float(r["kappa_sem"]), float(r["kappa_std"]) / math.sqrt(2), places=6)
        figures = os.path.join(out, "max_overlap_base", "figures")
        self.assertTrue(os.path.getsize(os.path.join(figures, "kappa_vs_rate.png")) > 1000)

    def test_archive_keeps_the_results_and_restore_puts_them_back_for_the_same_scenes_only(self):
        dest = os.path.join(self.tmp, "archive")
        r = campaign("archive", self.root, dest)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("8 finished runs archived", r.stdout)
        self.assertEqual(sorted(os.listdir(dest)), sorted(self.mtimes))
        run = next(iter(self.mtimes))
        files = set(os.listdir(os.path.join(dest, run)))
        self.assertLessEqual({"summary.json", "scene.toml", "campaign_scene.toml"}, files)
        self.assertFalse({"checkpoint.bin", "timeseries.tsv", "pair_distribution_lab.tsv"} & files)
        self.assertIn("timeseries.tsv.gz", files)   # compressed, for the half-window test
        self.assertIn("0 finished runs archived in", campaign("archive", self.root, dest).stdout)   # nothing new
        # The archive is a folder of run folders: the analysis reads it as it reads the runs.
        analyse = lambda *folders: subprocess.run([os.path.join(SCRIPTS, "suspflow-analyze"), *folders],
                                                  capture_output=True, text=True, env=ENV).stdout
        finished = [os.path.join(self.root, "runs", rid) for rid in self.mtimes]
        self.assertEqual(analyse(dest), analyse(*finished))

        fresh = os.path.join(self.tmp, "fresh")
        self.assertEqual(campaign("expand", self.path, "--root", fresh).returncode, 0)
        r = campaign("restore", fresh, dest)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("8 runs restored", r.stdout)
        self.assertIn("9 runs: 8 complete, 1 pending", campaign("status", fresh).stdout)
        for rid in self.mtimes:
            for name in ("summary.json", "pair_distribution_lab.tsv", "contact_angles.tsv", "timeseries.tsv"):
                a, b = (os.path.join(top, "runs", rid, name) for top in (self.root, fresh))
                if os.path.exists(a):
                    with open(a, "rb") as fa, open(b, "rb") as fb:
                        self.assertEqual(fa.read(), fb.read(), f"{rid}/{name}")
        self.assertIn("0 runs restored", campaign("restore", fresh, dest).stdout)

        # An archive of a build before the contact-law keys (physics.md 5.5-5.8) and the
        # lubrication cutoff (4.2) holds scenes without them: they read as the Coulomb law without
        # cohesion or rolling resistance and the sharp cutoff ("auto" without Brownian forces),
        # so the runs restore.
        older = os.path.join(self.tmp, "older_archive")
        shutil.copytree(dest, older)
        for rid in os.listdir(older):
            path = os.path.join(older, rid, "scene.toml")
            with open(path) as f:
                lines = [l for l in f if l.split("=")[0].strip() not in
                         ("friction", "critical_load", "max_tangential_force", "cohesion", "lub_cutoff",
                          "mu_rolling", "kr", "mu_twisting", "kw")]
            with open(path, "w") as f:
                f.writelines(lines)
        again = os.path.join(self.tmp, "again")
        self.assertEqual(campaign("expand", self.path, "--root", again).returncode, 0)
        r = campaign("restore", again, older)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("8 runs restored", r.stdout)

        # Another scene (a longer strain) is not these results: refused, nothing restored.
        other = os.path.join(self.tmp, "other")
        longer = write(self.tmp, "longer.toml", SWEEP.format(root=other, base=BASE, strain=0.2, transient=0.05))
        self.assertEqual(campaign("expand", longer).returncode, 0)
        r = campaign("restore", other, dest)
        self.assertEqual(r.returncode, 2)
        self.assertRegex(r.stderr, r"the scenes of 8 archived runs differ from those of .*other.*"
                                   r"key run\.strain\); nothing restored")
        self.assertIn("9 runs: 9 pending", campaign("status", other).stdout)

        # A key that moves only the cost (the skin) is named, and left out on request.
        skinned = os.path.join(self.tmp, "skinned")
        text = SWEEP.format(root=skinned, base=BASE, strain=0.1, transient=0.05).replace(
            "[axes]", "numerics.skin = 0.3\n[axes]", 1)
        self.assertEqual(campaign("expand", write(self.tmp, "skinned.toml", text)).returncode, 0)
        r = campaign("restore", skinned, dest)
        self.assertEqual(r.returncode, 2)
        self.assertIn("key numerics.skin); nothing restored", r.stderr)
        r = campaign("restore", skinned, dest, "--ignore", "numerics.skin")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("8 runs restored", r.stdout)

    def test_z_retry_failed_reruns_only_the_failed_run(self):
        r = campaign("run", self.root, "--jobs", "2", "--retry-failed")
        self.assertEqual(r.returncode, 1)
        self.assertEqual(joblog_ids(self.root), [FAILING])


class InterruptAndResume(unittest.TestCase):
    def test_an_interrupted_campaign_resumes_from_the_checkpoint(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = os.path.join(tmp, "long")
            path = small_campaign(tmp, "long.toml", root, "flow = [\"shear\"]\nrate = [0.02]\nseed = [1]\n", 1.0, 0.5)
            self.assertEqual(campaign("expand", path).returncode, 0)
            rid = "shear_rate0.02_seed1"
            proc, out = stop_at_first_checkpoint(root, rid)
            self.assertEqual(proc.returncode, 1)
            self.assertIn(f"interrupted: {rid}: interrupted (checkpointed; resumes)", out)
            self.assertFalse(os.path.exists(os.path.join(root, "runs", rid, "summary.json")))
            # keep carries the stopped run, checkpoint and all, to a campaign expanded elsewhere.
            kept = os.path.join(tmp, "kept")
            r = campaign("keep", root, kept)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("1 stopped runs kept in", r.stdout)
            names = set(os.listdir(os.path.join(kept, rid)))
            self.assertIn("checkpoint.bin", names)
            self.assertFalse(names & {"run.lock", "checkpoint.prev.bin", "summary.json"}, names)
            self.assertIn("0 stopped runs kept in", campaign("keep", root, kept).stdout)   # already as far
            carried = os.path.join(tmp, "carried")
            self.assertEqual(campaign("expand", path, "--root", carried).returncode, 0)
            r = campaign("restore", carried, kept)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("0 runs restored from", r.stdout)
            self.assertIn("1 stopped runs put back to resume", r.stdout)
            r = campaign("run", carried)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            with open(os.path.join(carried, "logs", f"{rid}.log")) as f:
                self.assertRegex(f.read(), r"resuming from .*checkpoint.bin at strain 0\.[1-9]")
            r = campaign("run", root)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            with open(os.path.join(root, "logs", f"{rid}.log")) as f:
                log = f.read()
            self.assertRegex(log, r"resuming from .*checkpoint.bin at strain 0\.[1-9]")
            self.assertEqual(log.count("=== exit"), 2)
            # The resumed run's results are those of the same campaign run without a stop.
            whole = os.path.join(tmp, "whole")
            path = small_campaign(tmp, "whole.toml", whole, "flow = [\"shear\"]\nrate = [0.02]\nseed = [1]\n", 1.0, 0.5)
            self.assertEqual(campaign("expand", path).returncode, 0)
            r = campaign("run", whole)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

            def results(folder):
                out = {}
                for name in ("timeseries.tsv", "pair_distribution_lab.tsv", "pair_distribution_principal.tsv",
                             "contact_angles.tsv", "summary.json"):
                    with open(os.path.join(folder, "runs", rid, name)) as f:
                        out[name] = [l for l in f if "wall_seconds" not in l]
                return out
            self.assertEqual(results(root), results(whole), "interrupted and resumed == uninterrupted, bitwise")
            self.assertEqual(results(carried), results(whole), "kept, restored elsewhere and resumed, bitwise")
            # Complete here: the kept copy goes, and a restore into a finished root changes nothing.
            self.assertIn("1 removed there as complete here", campaign("keep", root, kept).stdout)
            self.assertFalse(os.path.exists(os.path.join(kept, rid)))


class RestoreUnderOtherNumerics(unittest.TestCase):
    """A stopped run kept under one [numerics] and restored, with --ignore, into a campaign
    expanded under another resumes there with --retune; an ignored key outside [numerics]
    is refused at restore, because the checkpoint resumes only under its own physics."""

    def test_a_kept_run_resumes_under_the_new_numerics_and_other_physics_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            axes = "flow = [\"shear\"]\nrate = [0.02]\nseed = [1]\n"
            root = os.path.join(tmp, "old")
            path = small_campaign(tmp, "old.toml", root, axes, 1.0, 0.5)
            self.assertEqual(campaign("expand", path).returncode, 0)
            rid = "shear_rate0.02_seed1"
            stop_at_first_checkpoint(root, rid)
            kept = os.path.join(tmp, "kept")
            self.assertEqual(campaign("keep", root, kept).returncode, 0)

            def expanded(name, line):
                text = SMALL.format(root=os.path.join(tmp, name), base=BASE, strain=1.0, transient=0.5)
                text = text.replace("[scene]\n", f"[scene]\n{line}\n") + "[axes]\n" + axes
                self.assertEqual(campaign("expand", write(tmp, name + ".toml", text)).returncode, 0)
                return os.path.join(tmp, name)

            tighter = expanded("tighter", "numerics.solver_tolerance = 1e-7")
            r = campaign("restore", tighter, kept)
            self.assertEqual(r.returncode, 2)
            self.assertIn("key numerics.solver_tolerance); nothing restored", r.stderr)
            r = campaign("restore", tighter, kept, "--ignore", "numerics.solver_tolerance")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("1 stopped runs put back to resume (1 of them under this campaign's numerics", r.stdout)
            r = campaign("run", tighter)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            with open(os.path.join(tighter, "logs", f"{rid}.log")) as f:
                log = f.read()
            self.assertIn("--resume --retune", log)
            self.assertRegex(log, r"resuming from .*checkpoint.bin at strain 0\.[1-9]")
            with open(os.path.join(tighter, "runs", rid, "scene.toml"), "rb") as f:
                self.assertEqual(tomllib.load(f)["numerics"]["solver_tolerance"], 1e-7)

            # The same kept run under the same numerics resumes plainly, and leaves no mark.
            same = expanded("same", "")
            r = campaign("restore", same, kept, "--ignore", "numerics.solver_tolerance")
            self.assertNotIn("under this campaign's numerics", r.stdout)
            self.assertFalse(os.path.exists(os.path.join(same, "logs", f"{rid}.retune")))

            shorter = expanded("shorter", "physics.repulsion_length = 0.03")
            r = campaign("restore", shorter, kept, "--ignore", "physics.repulsion_length")
            self.assertEqual(r.returncode, 2)
            self.assertIn(f"the stopped run {rid} differs from {shorter} in key physics.repulsion_length", r.stderr)
            self.assertFalse(os.path.exists(os.path.join(shorter, "runs", rid, "checkpoint.bin")))


class RestoreFromAConfiguration(unittest.TestCase):
    """A run that started from a configuration file records its folder's copy; restore matches it
    by the copy's bytes against the file the new scene names."""

    def test_the_same_configuration_restores_and_another_is_refused_by_name(self):
        with tempfile.TemporaryDirectory() as tmp:
            packing = subprocess.run([os.path.join(ENV["SUSPFLOW_BIN"], "suspflow-init"), "--n", "50", "--phi", "0.5",
                                      "--aspect", "1:1:1", "--out", os.path.join(tmp, "conf.txt")],
                                     capture_output=True, text=True, env=ENV)
            self.assertEqual(packing.returncode, 0, packing.stderr)
            shutil.copy(os.path.join(tmp, "conf.txt"), os.path.join(tmp, "other.txt"))
            with open(os.path.join(tmp, "other.txt"), "a") as f:
                f.write("# another file\n")

            def campaign_file(name, root, config):
                return write(tmp, name, f"""[campaign]
root = "{root}"
base = "{BASE}"
[scene]
run.strain = 0.05
particles.config = "{config}"
output.transient = 0.01
output.snapshot_interval = 0
[axes]
flow = ["shear"]
rate = [0.05]
""")
            first = os.path.join(tmp, "first")
            self.assertEqual(campaign("expand", campaign_file("a.toml", first, "conf.txt")).returncode, 0)
            self.assertEqual(campaign("run", first).returncode, 0)
            archive = os.path.join(tmp, "archive")
            self.assertEqual(campaign("archive", first, archive).returncode, 0)
            self.assertTrue(os.path.exists(os.path.join(archive, "shear_rate0.05", "configuration.txt")))
            same = os.path.join(tmp, "same")
            self.assertEqual(campaign("expand", campaign_file("b.toml", same, "conf.txt")).returncode, 0)
            r = campaign("restore", same, archive)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("1 runs restored", r.stdout)
            other = os.path.join(tmp, "other")
            self.assertEqual(campaign("expand", campaign_file("c.toml", other, "other.txt")).returncode, 0)
            r = campaign("restore", other, archive)
            self.assertEqual(r.returncode, 2)
            self.assertIn("key particles.config); nothing restored", r.stderr)


class TimeLeft(unittest.TestCase):
    """The progress line's estimate: each queued run costs what the complete runs at its point
    (other seeds) cost, else the mean of every complete run."""

    def test_time_left_sums_the_costs_of_the_runs_still_queued(self):
        with tempfile.TemporaryDirectory() as root:
            head = "id\tscene\trun_dir\trun.rate\tparticles.generator.seed\n"
            runs = {"a1": ("0.01", "1", 100.0), "b1": ("0.1", "1", 1000.0),
                    "a2": ("0.01", "2", None), "b2": ("0.1", "2", None), "c1": ("0.05", "1", None)}
            with open(os.path.join(root, "manifest.tsv"), "w") as f:
                f.write(head + "".join(f"{i}\tscenes/{i}.toml\truns/{i}\t{rate}\t{seed}\n"
                                       for i, (rate, seed, _) in runs.items()))
            for rid, (_, _, seconds) in runs.items():
                if seconds is not None:
                    os.makedirs(os.path.join(root, "runs", rid))
                    with open(os.path.join(root, "runs", rid, "summary.json"), "w") as f:
                        f.write(f'{{"wall_seconds": {seconds}}}')
            rows = campaign_local.cr.read_manifest(root)
            queued = ["a2", "b2", "c1"]
            self.assertEqual(campaign_local.duration_estimates(root, rows, queued),
                             {"a2": 100.0, "b2": 1000.0, "c1": 550.0})
            progress = campaign_local.Progress(5, 2, 3, 2,
                                               estimate=lambda: campaign_local.duration_estimates(root, rows, queued))
            self.assertIn("time left ~14 min", progress.line([]))                  # (100 + 1000 + 550) / 2 s
            self.assertIn("time left ~5 min", progress.line([(2, 0, 990.0, 0)]))   # b2 done: (100 + 550) / 2
            # Without estimates: this invocation's mean runtime times the rounds left.
            self.assertIn("time left ~16 min", campaign_local.Progress(5, 2, 3, 2).line([(1, 0, 990.0, 0)]))

    def test_a_newer_build_midway_scales_the_older_runtimes(self):
        with tempfile.TemporaryDirectory() as root:
            head = "id\tscene\trun_dir\trun.rate\tparticles.generator.seed\n"
            # a: both builds (the new one 2x faster: 50 against 100 s); b: the old build only.
            runs = {"a1": ("0.01", "1", 100.0, "0.1.0"), "a2": ("0.01", "2", 50.0, "0.2.0"),
                    "b1": ("0.1", "1", 1000.0, "0.1.0"), "a3": ("0.01", "3", None, None),
                    "b2": ("0.1", "2", None, None), "c1": ("0.05", "1", None, None)}
            with open(os.path.join(root, "manifest.tsv"), "w") as f:
                f.write(head + "".join(f"{i}\tscenes/{i}.toml\truns/{i}\t{rate}\t{seed}\n"
                                       for i, (rate, seed, _, _) in runs.items()))
            for rid, (_, _, seconds, version) in runs.items():
                if seconds is not None:
                    os.makedirs(os.path.join(root, "runs", rid))
                    with open(os.path.join(root, "runs", rid, "summary.json"), "w") as f:
                        f.write(f'{{"wall_seconds": {seconds}, "version": "suspflow {version}"}}')
            rows = campaign_local.cr.read_manifest(root)
            # a3: the new build's 50 s; b2: the old 1000 s at the new build's pace (x 0.5);
            # c1 (no run at its point): the mean of the two points' estimates.
            self.assertEqual(campaign_local.duration_estimates(root, rows, ["a3", "b2", "c1"]),
                             {"a3": 50.0, "b2": 500.0, "c1": 275.0})


class SlurmScript(unittest.TestCase):
    """The array script without a cluster (tests/slurm/ submits it for real)."""

    def test_array_packs_the_runs_left_and_asks_for_a_warning(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = os.path.join(tmp, "s")
            path = small_campaign(tmp, "s.toml", root, "flow = [\"shear\", \"extension\"]\nrate = {range = [1, 4]}\nseed = [1]\n")
            self.assertEqual(campaign("expand", path).returncode, 0)
            os.makedirs(os.path.join(root, "runs", "shear_rate1_seed1"), exist_ok=True)
            write(os.path.join(root, "runs", "shear_rate1_seed1"), "summary.json", "{}")
            r = campaign("slurm", root, "--runs-per-task", "3", "--time", "2:00:00", "--warn", "120",
                         "--partition", "short")
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(root, "slurm", "array.sh")) as f:
                script = f.read()
            for line in ("#SBATCH --array=0-2", "#SBATCH --cpus-per-task=3", "#SBATCH --ntasks=1",
                         "#SBATCH --signal=B:USR1@120", "#SBATCH --time=2:00:00", "#SBATCH --partition=short"):
                self.assertIn(line, script)
            run_list = re.search(r"^list=(\S+)$", script, re.M).group(1)
            with open(run_list) as f:
                ids = f.read().split()
            self.assertEqual(len(ids), 7)
            self.assertNotIn("shear_rate1_seed1", ids)
            self.assertEqual(subprocess.run(["bash", "-n", os.path.join(root, "slurm", "array.sh")]).returncode, 0)
            # The array-size cap packs more runs per task instead.
            r = campaign("slurm", root, "--runs-per-task", "1", "--max-array", "2")
            self.assertIn("7 runs, 4 per array task", r.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
