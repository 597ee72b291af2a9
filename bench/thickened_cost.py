#!/usr/bin/python3
"""The table of bench/thickened_cost.sh: kappa, Z, sliding, kn and the cost of each run, with the
default's speed against each of the others.
    bench/thickened_cost.py RUN_FOLDER FLOW"""
import csv
import json
import os
import sys


def kn_range(folder):
    """(smallest, last) kn of a run's time series."""
    with open(os.path.join(folder, "timeseries.tsv")) as f:
        series = list(csv.DictReader((l for l in f if not l.startswith("#")), delimiter="\t"))
    return min(float(r["kn"]) for r in series), float(series[-1]["kn"])


root, flow = sys.argv[1], sys.argv[2]
runs = {}
for kind in ("default", "dtmax", "explicit", "unresolved"):
    folder = os.path.join(root, f"{flow}_{kind}")
    if os.path.isfile(os.path.join(folder, "summary.json")):
        with open(os.path.join(folder, "summary.json")) as f:
            runs[kind] = (json.load(f), folder)
print("| run | kappa/eta0 | Z | sliding | kn (start–end) | steps/strain | strain/hour | default's speed over it |")
print("|---|---|---|---|---|---|---|---|")
speed = {k: 3600 * s["strain"] / s["wall_seconds"] for k, (s, _) in runs.items()}
for kind, (s, folder) in runs.items():
    kn_min, kn_end = kn_range(folder)
    ratio = f"{speed['default'] / speed[kind]:.2f}" if "default" in speed else "–"
    print(f"| {kind} | {s['kappa']['mean']:.1f} ± {s['kappa']['sem']:.1f} | {s['contacts_per_particle']['mean']:.2f} | "
          f"{s['sliding_fraction']['mean']:.3f} | {kn_min:.3g}–{kn_end:.3g} | {s['steps'] / s['strain']:.0f} | "
          f"{speed[kind]:.1f} | {ratio} |")
