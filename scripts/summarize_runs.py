#!/usr/bin/python3
"""summarize_runs.py: one markdown table row per run folder summary.json (mean +- sem)."""
import json
import os
import sys


def fmt(entry, digits=3):
    if entry is None or entry.get("mean") is None:
        return "n/a"
    mean, sem = entry["mean"], entry.get("sem")
    return f"{mean:.{digits}g} ± {sem:.2g}" if sem is not None else f"{mean:.{digits}g}"


def main(paths):
    rows = []
    for path in paths:
        with open(path) as f:
            s = json.load(f)
        scene = os.path.join(os.path.dirname(path), "scene.toml")
        ratio = "1"
        if os.path.exists(scene):
            for line in open(scene):
                if line.strip().startswith("size_ratio"):
                    ratio = line.split("=")[1].strip()
        rows.append((s["flow"], float(ratio), s["rate"], s))
    rows.sort(key=lambda r: (r[1], r[0], r[2]))
    print("| flow | a2/a1 | rate | kappa/eta0 | p/(eta0 eps_dot) | lambda0/eta0 | lambda3/eta0 | angle (deg) | Z | max overlap (a) | strain | steps | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for flow, ratio, rate, s in rows:
        print(f"| {flow} | {ratio:g} | {rate:g} | {fmt(s['kappa'])} | {fmt(s['pressure'])} | {fmt(s['lambda0'])} | "
              f"{fmt(s['lambda3'])} | {fmt(s['angle'])} | {fmt(s['contacts_per_particle'])} | "
              f"{s['max_overlap_whole_run']:.3g} | {s['strain']:g} | {s['steps']} | {s['wall_seconds']:.0f} |")


if __name__ == "__main__":
    main(sys.argv[1:])
