#!/usr/bin/python3
"""Stability at the extremes: short runs at the edges of the parameter space.

Each case changes one thing from a base scene (N = 200, phi = 0.54, rate 0.02, mu = 1, strain
0.2) and must finish with finite stresses, the largest overlap below 0.1 of the smaller radius
and every sampled solver residual at most twice the scene's solver_tolerance (the true
residual of a CG solve may drift a little from the recurrence it stops on); a case the scene validation refuses must say
why (exit 2 with a message).  Writes a markdown table (case, outcome, steps, dt range, max
overlap, kappa, residual, wall) to --out (default: stdout) and exits 1 if a case fails.

  scripts/extremes_matrix.py [--build build] [--root runs/extremes] [--out table.md] [--only NAME ...]
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
import tomllib

BASE = {"particles.generator.n": 200, "run.rate": 0.02, "run.strain": 0.2, "output.interval": 0.005,
        "output.microstructure": "false", "output.snapshot_interval": 0}

# name, flow, overrides, expectation: "run" (finishes within the limits), "refused" (the scene
# validation says why, exit 2) or "stops" (contacts too soft for the case: the run stops with
# exit 4 and a message that names the overlap and what to change).
CASES = [
    ("phi 0.40", "shear", {"particles.generator.phi": 0.40}, "run"),
    ("phi 0.58", "shear", {"particles.generator.phi": 0.58}, "run"),
    # Frictional phi 0.62 is above jamming (about 0.58 at mu >= 0.5): the overlaps grow with
    # strain whatever kn is, so these run to strain 0.5, well past the 0.1 a limit (at 0.2 they
    # ended within a few percent of it, on either side as the trajectory changed).
    ("phi 0.62", "shear", {"particles.generator.phi": 0.62, "run.strain": 0.5}, "stops"),
    ("rate 1e-4", "shear", {"run.rate": 1e-4}, "run"),
    ("rate 10", "shear", {"run.rate": 10}, "run"),
    ("kn 1e2", "shear", {"physics.kn": 1e2}, "stops"),
    ("kn 1e2 at rate 1e-3", "shear", {"physics.kn": 1e2, "run.rate": 1e-3}, "run"),
    ("kn 1e6", "shear", {"physics.kn": 1e6}, "run"),
    ("delta 1e-5", "shear", {"physics.lub_regularisation": 1e-5}, "run"),
    ("delta 1e-2", "shear", {"physics.lub_regularisation": 1e-2}, "run"),
    ("mu 0", "shear", {"physics.mu": 0}, "run"),
    ("mu 10", "shear", {"physics.mu": 10}, "run"),
    ("size ratio 4", "shear", {"particles.generator.size_ratio": 4, "particles.generator.n": 800,
                               "particles.generator.aspect": "[5,5,5]"}, "run"),
    ("size ratio 4, extension", "extension", {"particles.generator.size_ratio": 4, "particles.generator.n": 800,
                                          "particles.generator.aspect": "[5,5,5]"}, "run"),
    ("N 2 at phi 0.54", "shear", {"particles.generator.n": 2}, "refused"),
    ("N 2 at phi 0.01", "shear", {"particles.generator.n": 2, "particles.generator.phi": 0.01,
                                  "particles.generator.aspect": "[1,1,1]", "run.strain": 1.0}, "run"),
    ("N 32000", "shear", {"particles.generator.n": 32000, "run.strain": 2e-4, "output.interval": 1e-4}, "run"),
    ("KR strain 200 (104 remaps)", "extension", {"particles.generator.n": 50, "particles.generator.aspect": "[1,1,1]",
                                                 "run.strain": 200, "run.rate": 0.01, "output.interval": 0.5,
                                                 "output.checkpoint_interval": 10}, "run"),
    ("rate 10, extension", "extension", {"run.rate": 10}, "run"),
    ("phi 0.62, extension", "extension", {"particles.generator.phi": 0.62, "run.strain": 0.5}, "stops"),
    ("phi 0.62, kn 1e5", "shear", {"particles.generator.phi": 0.62, "physics.kn": 1e5, "run.strain": 0.5}, "stops"),
    ("phi 0.62, kn 1e5, extension", "extension", {"particles.generator.phi": 0.62, "physics.kn": 1e5, "run.strain": 0.5}, "stops"),
    ("phi 0.62, mu 0", "shear", {"particles.generator.phi": 0.62, "physics.mu": 0}, "run"),
    ("phi 0.62, mu 0, extension", "extension", {"particles.generator.phi": 0.62, "physics.mu": 0}, "run"),
    # The block-Jacobi solver at the cases that stiffen the matrix most.
    ("block-jacobi, phi 0.62, mu 0", "shear", {"numerics.solver": '"block-jacobi"', "particles.generator.phi": 0.62,
                                               "physics.mu": 0}, "run"),
    ("block-jacobi, kn 1e6", "shear", {"numerics.solver": '"block-jacobi"', "physics.kn": 1e6}, "run"),
    ("block-jacobi, delta 1e-5", "shear", {"numerics.solver": '"block-jacobi"', "physics.lub_regularisation": 1e-5}, "run"),
    ("block-jacobi, rate 10", "shear", {"numerics.solver": '"block-jacobi"', "run.rate": 10}, "run"),
    ("block-jacobi, size ratio 4, extension", "extension", {"numerics.solver": '"block-jacobi"',
                                                            "particles.generator.size_ratio": 4, "particles.generator.n": 800,
                                                            "particles.generator.aspect": "[5,5,5]"}, "run"),
    ("block-jacobi, N 32000", "shear", {"numerics.solver": '"block-jacobi"', "particles.generator.n": 32000,
                                        "run.strain": 2e-4, "output.interval": 1e-4}, "run"),
]


def read_series(path):
    with open(path) as f:
        lines = [l.rstrip("\n").split("\t") for l in f if l.strip() and not l.startswith("#")]
    names = lines[0]
    rows = [dict(zip(names, map(float, r))) for r in lines[1:] if len(r) == len(names)]
    return rows


def run_case(build, root, name, flow, overrides, expect):
    folder = os.path.join(root, name.replace(" ", "_").replace(",", "").replace("(", "").replace(")", ""))
    shutil.rmtree(folder, ignore_errors=True)
    args = [os.path.join(build, "apps", f"suspflow-{flow}"), "--out", folder, "--threads", "1"]
    for k, v in {**BASE, **overrides}.items():
        args += ["--set", f"{k}={v}"]
    t0 = time.time()
    p = subprocess.run(args, capture_output=True, text=True,
                       env=dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1"))
    wall = time.time() - t0
    row = {"case": f"{name} ({flow})" if "extension" not in name and flow == "extension" else name,
           "wall": wall, "rc": p.returncode}
    message = (p.stderr.strip().splitlines() or [""])[-1]
    if p.returncode != 0:
        row["outcome"] = "refused (exit 2): " + message if p.returncode == 2 else f"FAILED (exit {p.returncode}): {message}"
        if p.returncode == 4:
            row["outcome"] = "stops (exit 4): " + message
        row["ok"] = ((expect == "refused" and p.returncode == 2) or (expect == "stops" and p.returncode == 4)) \
            and len(message) > 20
        return row
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    series = read_series(os.path.join(folder, "timeseries.tsv"))
    dts = [r["dt"] for r in series if r["dt"] > 0]
    finite = all(math.isfinite(r[k]) for r in series for k in r)
    overlap = summary["max_overlap_whole_run"]
    residual = summary["max_residual_sampled"]
    row.update(steps=summary["steps"], dt_min=min(dts) if dts else float("nan"), dt_max=max(dts) if dts else float("nan"),
               overlap=overlap, kappa=summary["kappa"]["mean"], residual=residual,
               iterations=summary["pcg_iterations"] / max(summary["pcg_solves"], 1), fallbacks=summary["pcg_fallbacks"])
    problems = []
    if not finite:
        problems.append("non-finite output")
    if not overlap < 0.1:   # in units of the small radius a
        problems.append("overlap >= 0.1 a")
    with open(os.path.join(folder, "scene.toml"), "rb") as f:
        tolerance = tomllib.load(f)["numerics"]["solver_tolerance"]
    if not residual <= 2 * tolerance:
        problems.append(f"residual > 2 x solver_tolerance = {2 * tolerance:.2g}")
    if expect != "run":
        problems.append(f"finished but was expected to be {expect}")
    row["outcome"] = "ok" if not problems else "FAILED: " + ", ".join(problems)
    row["ok"] = not problems
    return row


def fmt(x, spec):
    return format(x, spec) if isinstance(x, (int, float)) and math.isfinite(x) else "–"


def table(rows):
    out = ["| case | outcome | steps | dt range (strain) | max overlap (a) | kappa/eta0 | max residual | "
           "iterations per solve (fallbacks) | wall s |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        dt = f"{fmt(r.get('dt_min'), '.2g')} – {fmt(r.get('dt_max'), '.2g')}" if "steps" in r else "–"
        iterations = f"{fmt(r.get('iterations'), '.1f')} ({r['fallbacks']})" if "fallbacks" in r else "–"
        out.append(f"| {r['case']} | {r['outcome']} | {r.get('steps', '–')} | {dt} | {fmt(r.get('overlap'), '.3g')} | "
                   f"{fmt(r.get('kappa'), '.4g')} | {fmt(r.get('residual'), '.2g')} | {iterations} | {r['wall']:.1f} |")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--root", default="runs/extremes")
    ap.add_argument("--out")
    ap.add_argument("--only", nargs="*", help="case names to run (default: all)")
    a = ap.parse_args()
    os.makedirs(a.root, exist_ok=True)
    rows = []
    for name, flow, overrides, expect in CASES:
        if a.only and name not in a.only:
            continue
        rows.append(run_case(a.build, a.root, name, flow, overrides, expect))
        print(f"{rows[-1]['case']}: {rows[-1]['outcome']} ({rows[-1]['wall']:.1f} s)", file=sys.stderr, flush=True)
    text = table(rows)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
    print(text)
    sys.exit(0 if all(r["ok"] for r in rows) else 1)


if __name__ == "__main__":
    main()
