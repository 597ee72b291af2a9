#!/usr/bin/python3
"""A stress-controlled run at the steady stress of a rate-controlled one gives the same state.

  test_stress_control_matches_rate.py BUILD_DIR [WORK_DIR]

Shear, N = 200, phi = 0.50, from the same generated packing: first at rate 0.1 (a contact
network forms there), strain 5, averages over 2-5; then with run.control = "stress" at the mean
eps_dot kappa of that window.  kappa, Z and the rate must agree within twice their combined
block-average errors (physics.md 8.7).  About 6 minutes on one core; label `long`.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

BUILD = sys.argv[1]
ENV = dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checklist import check, failures  # noqa: E402

COMMON = ["--set", "particles.generator.n=200", "--set", "particles.generator.phi=0.5",
          "--set", "particles.generator.aspect=[5,5,2]", "--set", "output.transient=2",
          "--set", "output.snapshot_interval=0", "--set", "output.microstructure=false",
          "--strain", "5", "--threads", "1"]


def run(out, *args):
    r = subprocess.run([os.path.join(BUILD, "apps", "suspflow-shear"), *COMMON, *args, "--out", out],
                       env=ENV, capture_output=True, text=True)
    check(r.returncode == 0, f"{' '.join(args)}: exit {r.returncode}" + ("" if r.returncode == 0 else " " + r.stderr[-300:]))
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def mean_column(folder, name, start):
    with open(os.path.join(folder, "timeseries.tsv")) as f:
        rows = [l.rstrip("\n").split("\t") for l in f if not l.startswith("#")]
    k = rows[0].index(name)
    values = [float(r[k]) for r in rows[1:] if float(r[0]) >= start - 1e-12]
    return sum(values) / len(values)


def agree(name, a, a_sem, b, b_sem):
    combined = math.hypot(a_sem, b_sem)
    check(abs(a - b) <= 2 * combined,
          f"{name}: rate control {a:.4g} +- {a_sem:.2g}, stress control {b:.4g} +- {b_sem:.2g} "
          f"(difference {abs(a - b) / combined:.2f} combined errors; allowed 2)")


work = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp()
rate_run = os.path.join(work, "rate")
held = run(rate_run, "--rate", "0.1")
target = mean_column(rate_run, "stress", 2.0)
print(f"rate 0.1: eps_dot kappa = {target:.6g} F_R(0)/a^2 over strain 2-5; kappa {held['kappa']['mean']:.4g}")
free = run(os.path.join(work, "stress"), "--stress", repr(target))
check(free["control"] == "stress" and abs(free["stress"] - target) <= 1e-9 * target,
      f"the second run holds the stress: {free['control']}, {free['stress']!r} against {target!r}")
agree("kappa", held["kappa"]["mean"], held["kappa"]["sem"], free["kappa"]["mean"], free["kappa"]["sem"])
agree("contacts_per_particle", held["contacts_per_particle"]["mean"], held["contacts_per_particle"]["sem"],
      free["contacts_per_particle"]["mean"], free["contacts_per_particle"]["sem"])
agree("rate", 0.1, 0.0, free["rate"], free["rate_sem"])
sys.exit(1 if failures else 0)
