#!/usr/bin/python3
"""scripts/paper_table_check.py on summaries holding the single-seed table of docs/results.md
(N = 500, strain 10): they pass, and each injected fault fails its check: a run that did not
finish, contacts below thickening, no thickening, a rotated extension, a large overlap.

    /usr/bin/python3 tests/python/test_paper_table_check.py
"""
import copy
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "scripts"))
import paper_table_check as ptc  # noqa: E402

# flow, a2/a1, rate: kappa, sem, p, angle, sem, Z, max overlap (docs/results.md, single-seed table)
TABLE = {("extension", "1.0", "0.005"): (50.7, 0.71, 100, 0.121, 0.21, 0, 0.00387),
         ("extension", "1.0", "0.01"): (48.6, 0.74, 85.4, -0.289, 0.29, 0.00523, 0.00394),
         ("extension", "1.0", "0.02"): (58, 2, 90.3, 0.617, 0.58, 0.316, 0.0149),
         ("extension", "1.0", "0.05"): (78.4, 1.3, 103, -0.161, 0.44, 1.44, 0.00133),
         ("shear", "1.0", "0.005"): (43.9, 0.79, 90.8, 0.15, 0.49, 0, 0.00717),
         ("shear", "1.0", "0.01"): (31.9, 0.67, 59.1, -0.859, 0.51, 0.000351, 0.00583),
         ("shear", "1.0", "0.02"): (42.2, 0.99, 69.7, -0.343, 0.39, 0.129, 0.00863),
         ("shear", "1.0", "0.05"): (55.1, 2.2, 73.9, -0.698, 0.5, 0.985, 0.0011),
         ("extension", "1.4", "0.005"): (44.2, 0.65, 73.7, 0.0307, 0.31, 0, 0),
         ("extension", "1.4", "0.05"): (85.7, 11, 110, 0.652, 0.23, 1.36, 0.00897),
         ("shear", "1.4", "0.005"): (42.3, 0.41, 73.7, 1.08, 0.32, 0, 0.00258),
         ("shear", "1.4", "0.05"): (76.4, 2.3, 96.1, 1.1, 0.35, 1.39, 0.0104)}


def summaries():
    out = {}
    for key, (kappa, ks, p, angle, asem, z, overlap) in TABLE.items():
        out[key] = {"kappa": {"mean": kappa, "sem": ks}, "pressure": {"mean": p, "sem": 1.0},
                    "angle": {"mean": angle, "sem": asem}, "contacts_per_particle": {"mean": z, "sem": 0.01},
                    "max_overlap_whole_run": overlap}
    return out


def run_check(runs):
    with tempfile.TemporaryDirectory() as tmp:
        for (flow, ratio, rate), s in runs.items():
            os.makedirs(os.path.join(tmp, f"{flow}_ratio{ratio}_rate{rate}"))
            with open(os.path.join(tmp, f"{flow}_ratio{ratio}_rate{rate}", "summary.json"), "w") as f:
                json.dump(s, f)
        loaded, missing = ptc.load(tmp)
        return missing, [what for ok, what, *_ in ptc.checks(loaded) if not ok]


class PaperTableCheck(unittest.TestCase):
    def test_the_recorded_table_passes(self):
        self.assertEqual(run_check(summaries()), ([], []))

    def faulty(self, key, change):
        runs = copy.deepcopy(summaries())
        change(runs[key])
        return run_check(runs)[1]

    def test_a_run_that_did_not_finish_fails(self):
        runs = summaries()
        del runs[("shear", "1.4", "0.05")]
        self.assertEqual(len(run_check(runs)[0]), 1)

    def test_contacts_below_thickening_fail(self):
        failed = self.faulty(("shear", "1.0", "0.005"), lambda s: s["contacts_per_particle"].update(mean=0.5))
        self.assertEqual(failed, ["shear a2/a1 1 rate 0.005: contacts per particle below thickening"])

    def test_no_thickening_fails(self):
        failed = self.faulty(("extension", "1.4", "0.05"), lambda s: s["kappa"].update(mean=44.0))
        self.assertIn("extension a2/a1 1.4: kappa(0.05) / kappa(0.005) (shear thickening)", failed)

    def test_a_rotated_extension_fails(self):
        failed = self.faulty(("extension", "1.0", "0.02"), lambda s: s["angle"].update(mean=5.0))
        self.assertEqual(failed, ["extension a2/a1 1 rate 0.02: reorientation angle zero within 1 deg + 3 sem"])

    def test_a_large_overlap_fails(self):
        failed = self.faulty(("shear", "1.0", "0.05"), lambda s: s.update(max_overlap_whole_run=0.08))
        self.assertEqual(failed, ["shear a2/a1 1 rate 0.05: largest overlap of the whole run (a)"])


if __name__ == "__main__":
    unittest.main()
