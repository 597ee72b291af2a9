#!/usr/bin/python3
"""The table of bench/stiffness_feedback.sh: kappa, p, Z, the largest overlap per 0.1 of strain
and the stiffnesses over the averaging window, and the cost, for each run folder."""
import csv
import json
import os
import statistics
import sys


def rows(folder):
    with open(os.path.join(folder, "timeseries.tsv")) as f:
        return list(csv.DictReader((l for l in f if not l.startswith("#")), delimiter="\t"))


def window_maxima(series, start, end, width=0.1):
    out, a = [], start
    while a < end - 1e-9:
        w = [float(r["max_overlap"]) for r in series if a - 1e-9 <= float(r["strain"]) < a + width - 1e-9]
        if w:
            out.append(max(w))
        a += width
    return out


root = sys.argv[1]
print("| run | kappa/eta0 | p | Z | sliding | largest overlap per 0.1 (mean) | kn over the window | kt/kn at the end | steps/strain | strain/hour |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name in sorted(d for d in os.listdir(root) if os.path.isfile(os.path.join(root, d, "summary.json"))):
    folder = os.path.join(root, name)
    with open(os.path.join(folder, "summary.json")) as f:
        s = json.load(f)
    series = rows(folder)
    lo, hi = s["averaging_window"]
    kn = [float(r["kn"]) for r in series if float(r["strain"]) >= lo - 1e-9]
    peaks = window_maxima(series, lo, hi)
    print(f"| {name} | {s['kappa']['mean']:.1f} ± {s['kappa']['sem']:.1f} | {s['pressure']['mean']:.1f} | "
          f"{s['contacts_per_particle']['mean']:.2f} | {s['sliding_fraction']['mean']:.3f} | "
          f"{statistics.mean(peaks):.4f} | {min(kn):.3g}–{max(kn):.3g} | {s['kt_final'] / s['kn_final']:.2f} | "
          f"{s['steps'] / s['strain']:.0f} | {3600 * s['strain'] / s['wall_seconds']:.0f} |")
