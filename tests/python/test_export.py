#!/usr/bin/python3
"""Snapshots in the field's tools: short runs in the three cells (Lees-Edwards, Kraynik-Reinelt
across a remap, mixed at beta3 = 0.5) with output.gsd, read back with ASE (snapshots.xyz), and
with gsd.hoomd, gsd.pygsd and MDAnalysis (the engine's snapshots.gsd, and suspflow-export --gsd's
file made afterwards from the XYZ): the same particles, radii and cell, every position inside the
cell its file declares, the engine's frames stamped with the time step and the lab lattice.
ASE reads the 12 printed digits (compared to 1e-9); GSD stores float32 (compared to 2e-6 of the
cell size). MDAnalysis 2.4 reads a wrong box from tilted GSD frames; suspflow.export's
mdanalysis_universe gives the right one in every frame, and the test shows both. A fractional
coordinate equal in every reader proves the reader's box is the true deformed cell.

    /usr/bin/python3 tests/python/test_export.py BUILD_DIR
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest
import warnings

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import suspflow_export as se  # noqa: E402

BUILD = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(ROOT, "build")
ENV = dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
RUNS = {"shear": ["--strain", "0.3"], "extension": ["--strain", "2.1"],   # past the KR remap at 1.925
        "mixed": ["--beta3", "0.5", "--strain", "0.6"]}


def fractional(basis, x):
    f = np.linalg.solve(basis, np.asarray(x, dtype=float).T).T
    return f - np.floor(f)


def same_fractional(a, b, tol):
    d = a - b
    return np.abs(d - np.round(d)).max() <= tol   # equal modulo whole lattice vectors


class Export(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.folders = {}
        for flow, args in RUNS.items():
            out = os.path.join(cls.tmp.name, flow)
            r = subprocess.run([os.path.join(BUILD, "apps", f"suspflow-{flow}"), *args, "--set", "particles.generator.n=100",
                                "--set", "particles.generator.aspect=[1,1,1]", "--set", "output.snapshot_interval=0.1",
                                "--set", "physics.kn=1e4", "--set", "numerics.disp_max=4e-3", "--set", "numerics.dt_max=1e-3",
                                "--set", "output.gsd=true", "--threads", "1", "--out", out],
                               env=ENV, capture_output=True, text=True)
            assert r.returncode == 0, r.stderr[-400:]
            e = subprocess.run([os.path.join(ROOT, "scripts", "suspflow-export"), "--gsd", out, "--out",
                                os.path.join(out, "exported.gsd")], capture_output=True, text=True)
            assert e.returncode == 0, e.stderr
            cls.folders[flow] = out

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def frames(self, flow):
        return se.read_snapshots(os.path.join(self.folders[flow], "snapshots.xyz"))

    def test_ase_reads_the_cell_the_positions_and_the_radii(self):
        import ase.io
        for flow in RUNS:
            with self.subTest(flow=flow):
                atoms = ase.io.read(os.path.join(self.folders[flow], "snapshots.xyz"), ":")
                ours = self.frames(flow)
                self.assertEqual(len(atoms), len(ours))
                for a, (basis, types, x, radius, strain) in zip(atoms, ours):
                    self.assertLess(np.abs(np.array(a.cell).T - basis).max(), 1e-9)
                    self.assertLess(np.abs(a.positions - x).max(), 1e-9)
                    self.assertLess(np.abs(a.arrays["radius"] - radius).max(), 1e-12)
                    self.assertEqual(list(a.arrays["type"]), types)
                    self.assertAlmostEqual(a.info["strain"], strain, places=9)
                    self.assertTrue(all(a.pbc))

    def test_xyz_positions_lie_in_the_lattice_cell(self):
        for flow in RUNS:
            with self.subTest(flow=flow):
                for basis, types, x, radius, strain in self.frames(flow):
                    f = np.linalg.solve(basis, x.T)
                    self.assertTrue((f >= -1e-9).all() and (f < 1 + 1e-9).all())

    def test_gsd_holds_every_frame_in_the_true_cell(self):
        import gsd.hoomd
        for flow, name in [(flow, name) for flow in RUNS for name in ("snapshots.gsd", "exported.gsd")]:
            with self.subTest(flow=flow, file=name):
                ours = self.frames(flow)
                with gsd.hoomd.open(os.path.join(self.folders[flow], name), "rb") as t:
                    self.assertEqual(len(t), len(ours))
                    for frame, (basis, types, x, radius, strain) in zip(t, ours):
                        lx, ly, lz, xy, xz, yz = frame.configuration.box
                        box = np.array([[lx, xy * ly, xz * lz], [0, ly, yz * lz], [0, 0, lz]])
                        scale = np.abs(basis).max()
                        # The same cell up to a rotation: lengths and angles of the lattice vectors.
                        self.assertLess(np.abs(box.T @ box - basis.T @ basis).max(), 2e-6 * scale ** 2)
                        inside = np.linalg.solve(box, frame.particles.position.T.astype(float))
                        self.assertTrue((inside >= -0.5 - 1e-6).all() and (inside < 0.5 + 1e-6).all())
                        f_gsd = fractional(box, frame.particles.position + box @ np.full(3, 0.5))
                        self.assertTrue(same_fractional(f_gsd, fractional(basis, x), 2e-6))
                        self.assertLess(np.abs(frame.particles.diameter - 2 * radius).max(), 1e-6)
                        names = [frame.particles.types[k] for k in frame.particles.typeid]
                        self.assertEqual(names, types)
                        self.assertAlmostEqual(float(frame.log["suspflow/strain"][0]), strain, places=6)
                if flow == "extension":
                    self.assertGreater(len(ours), 20)   # frames before and after the remap

    def test_the_engine_stamps_each_frame_with_its_step_and_lattice(self):
        import gsd.hoomd
        import gsd.pygsd
        for flow in RUNS:
            with self.subTest(flow=flow):
                path = os.path.join(self.folders[flow], "snapshots.gsd")
                with gsd.hoomd.open(path, "rb") as t:
                    steps = [int(f.configuration.step) for f in t]
                    lattices = [np.array(f.log["suspflow/lattice"]) for f in t]
                with open(os.path.join(self.folders[flow], "summary.json")) as f:
                    total = json.load(f)["steps"]
                self.assertEqual(steps[0], 0)
                self.assertTrue(all(b > a for a, b in zip(steps, steps[1:])))
                self.assertEqual(steps[-1], total)
                for lattice, (basis, *_rest) in zip(lattices, self.frames(flow)):
                    self.assertLess(np.abs(lattice - basis).max(), 1e-9 * np.abs(basis).max())
                with open(path, "rb") as raw:   # the pure-Python reader of the file layer
                    f = gsd.pygsd.GSDFile(raw)
                    self.assertEqual(f.nframes, len(steps))
                    self.assertEqual(int(f.read_chunk(len(steps) - 1, "configuration/step")[0]), total)

    def test_mdanalysis_universe_has_the_true_box_of_every_frame(self):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for flow in RUNS:
                with self.subTest(flow=flow):
                    u = se.mdanalysis_universe(os.path.join(self.folders[flow], "snapshots.gsd"))
                    import MDAnalysis as mda
                    raw = mda.Universe(os.path.join(self.folders[flow], "snapshots.gsd"))
                    wrong = 0
                    for ts, raw_ts, (basis, *_rest) in zip(u.trajectory, raw.trajectory, self.frames(flow)):
                        lengths = np.linalg.norm(basis, axis=0)
                        self.assertLess(np.abs(ts.dimensions[:3] - lengths).max(), 2e-6 * lengths.max())
                        self.assertLess(np.abs(ts.dimensions[3:] - np.array(se.angles_deg(basis))).max(), 1e-3)
                        wrong += np.abs(raw_ts.dimensions[3:] - np.array(se.angles_deg(basis))).max() > 1e-2
                    self.assertGreater(wrong, 0, "MDAnalysis alone reads tilted boxes wrong (else drop the recipe)")

    def test_mdanalysis_reads_the_gsd_frames_and_the_box_of_an_untilted_cell(self):
        # MDAnalysis 2.4 (Debian 12) reads HOOMD's tilt factors xy, xz, yz as cosines of the cell
        # angles, so only an untilted box (each run's first frame: the cells start as rotated
        # rectangles) has the right dimensions there; positions and types are right in every frame.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import MDAnalysis as mda
            import gsd.hoomd
        for flow in RUNS:
            with self.subTest(flow=flow):
                ours = self.frames(flow)
                path = os.path.join(self.folders[flow], "snapshots.gsd")
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    u = mda.Universe(path)
                self.assertEqual(u.trajectory.n_frames, len(ours))
                with gsd.hoomd.open(path, "rb") as t:
                    for ts, frame, (basis, types, x, radius, strain) in zip(u.trajectory, t, ours):
                        self.assertLess(np.abs(u.atoms.positions - frame.particles.position).max(), 1e-6)
                        self.assertEqual(list(u.atoms.types), types)
                basis = ours[0][0]
                u.trajectory[0]
                lengths = np.linalg.norm(basis, axis=0)
                self.assertLess(np.abs(u.dimensions[:3] - lengths).max(), 2e-6 * lengths.max())
                self.assertLess(np.abs(u.dimensions[3:] - 90.0).max(), 1e-4)


if __name__ == "__main__":
    unittest.main()
