#!/usr/bin/python3
"""summary.json against a hand computation from timeseries.tsv, in both flows.

  test_summary_averages.py BUILD_DIR

Each run (N = 100, rate 0.05, strain 0.3, output.transient = 0.12) writes its time series and
its summary.  The mean of every averaged quantity must be the plain mean of its column over the
rows at strain >= transient, and its error the standard error of up to ten contiguous block
means (docs/physics.md 10): an averaging window off by one row, a wrong block split or a
column taken for another fails here.  The suspension's phi, a2/a1 and large-sphere share are
measured into summary.json, also for a run from a configuration file.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

BUILD = sys.argv[1]
ENV = dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
TRANSIENT = 0.12
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checklist import check, failures  # noqa: E402


def series(path):
    with open(path) as f:
        lines = [l.rstrip("\n").split("\t") for l in f if not l.startswith("#")]
    names = lines[0]
    return [dict(zip(names, map(float, row))) for row in lines[1:]]


def by_hand(values):
    n = len(values)
    mean = sum(values) / n
    blocks = min(10, n)
    means = []
    for b in range(blocks):
        part = values[b * n // blocks:(b + 1) * n // blocks]
        means.append(sum(part) / len(part))
    var = sum((m - mean) ** 2 for m in means) / (blocks - 1)
    return mean, math.sqrt(var / blocks)


def close(a, b):
    return abs(a - b) <= 1e-7 * max(abs(a), abs(b), 1e-9) + 1e-12


root = tempfile.mkdtemp(prefix="suspflow_summary_")
for flow in ("shear", "extension"):
    out = os.path.join(root, flow)
    app = os.path.join(BUILD, "apps", f"suspflow-{flow}")
    r = subprocess.run([app, "--set", "particles.generator.n=100", "--set", "particles.generator.aspect=[1,1,1]",
                        "--set", "numerics.disp_max=4e-3", "--set", f"output.transient={TRANSIENT}",
                        "--set", "output.snapshot_interval=0", "--rate", "0.05", "--strain", "0.3", "--out", out,
                        "--threads", "1"], env=ENV, capture_output=True, text=True)
    check(r.returncode == 0, f"{flow}: the run completes (rc {r.returncode}) {r.stderr[-200:]}")
    rows = series(os.path.join(out, "timeseries.tsv"))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    window = [row for row in rows if row["strain"] >= TRANSIENT - 1e-12]
    check(summary["samples_averaged"] == len(window) and len(window) == 19,
          f"{flow}: {summary['samples_averaged']} samples averaged, the {len(window)} rows at strain >= {TRANSIENT}")
    check(summary["averaging_window"] == [TRANSIENT, rows[-1]["strain"]],
          f"{flow}: averaging window {summary['averaging_window']}")
    # Every averaged quantity of summary.json is the time-series column of the same name.
    averaged = [key for key, v in summary.items() if isinstance(v, dict) and set(v) == {"mean", "sem"}]
    check(len(averaged) >= 18 and all(key in rows[0] for key in averaged),
          f"{flow}: each of the {len(averaged)} averaged quantities has its column: "
          f"{[key for key in averaged if key not in rows[0]] or 'none missing'}")
    for key in averaged:
        mean, sem = by_hand([row[key] for row in window if key in row])
        got = summary[key]
        check(close(got["mean"], mean) and close(got["sem"], sem),
              f"{flow} {key}: summary {got['mean']:.10g} ± {got['sem']:.6g}, by hand {mean:.10g} ± {sem:.6g}")
    worst = max(row["max_overlap"] for row in rows)
    check(close(summary["max_overlap_whole_run"], worst), f"{flow}: max_overlap_whole_run {worst:.6g} over every row")
    check(close(summary["kn_final"], rows[-1]["kn"]), f"{flow}: kn_final is the last row's kn")

    check(close(summary["phi"], 0.54) and summary["size_ratio"] == 1 and summary["large_volume_fraction"] == 0,
          f"{flow}: the suspension measured: phi {summary['phi']}, a2/a1 {summary['size_ratio']}")

# A run from a configuration file reports the suspension it ran (the scene has no generator), so
# the analysis groups it with generated runs of the same phi and a2/a1.
conf = os.path.join(root, "conf.txt")
r = subprocess.run([os.path.join(BUILD, "apps", "suspflow-init"), "--n", "100", "--phi", "0.5", "--size-ratio", "1.4",
                    "--aspect", "1:1:1", "--out", conf], env=ENV, capture_output=True, text=True)
check(r.returncode == 0, f"suspflow-init writes a configuration (rc {r.returncode}) {r.stderr[-200:]}")
out = os.path.join(root, "from_config")
r = subprocess.run([os.path.join(BUILD, "apps", "suspflow-shear"), "--config", conf, "--strain", "0.02",
                    "--set", "output.snapshot_interval=0", "--out", out, "--threads", "1"], env=ENV,
                   capture_output=True, text=True)
check(r.returncode == 0, f"the run from the configuration completes (rc {r.returncode}) {r.stderr[-200:]}")
with open(os.path.join(out, "summary.json")) as f:
    summary = json.load(f)
check(close(summary["phi"], 0.5) and close(summary["size_ratio"], 1.4) and abs(summary["large_volume_fraction"] - 0.5) < 0.01,
      f"from a configuration: phi {summary['phi']}, a2/a1 {summary['size_ratio']}, "
      f"large volume fraction {summary['large_volume_fraction']}")
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import suspflow_analysis  # noqa: E402
run = suspflow_analysis.Run(out, summary, suspflow_analysis.read_scene(os.path.join(out, "scene.toml")))
check(run.key[1:3] == (0.5, 1.4), f"the analysis groups it at phi 0.5, a2/a1 1.4: key {run.key}")

subprocess.run(["rm", "-rf", root])
if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all checks passed")
