#!/usr/bin/python3
"""The table of bench/stick_slip_error.sh: for each group (flow, rate, kn) and step, the deviation
of kappa(strain) from the group's reference (its finest step, without the iteration) with and
without the stick-slip iteration: the largest up to strain 0.2 and up to 0.4 (runs from the one
start follow each other early; later the suspension's chaos parts them), the mean sliding
fraction and the largest overlap up to 0.4, and solves per step.

    /usr/bin/python3 bench/stick_slip_error.py runs/stick_slip_error
"""
import json
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import package_path  # noqa: E402,F401
from suspflow.analysis import read_timeseries  # noqa: E402

M_T = 0.70   # the relative tangential mobility of two equal spheres in contact (physics.md 8.5)
NAME = re.compile(r"^(shear|extension)_r([0-9.e+-]+)_kn([0-9.e+-]+)_dt([0-9.e+-]+)_it([0-9]+)$")


def series(folder):
    t = read_timeseries(os.path.join(folder, "timeseries.tsv"))
    return {round(g, 6): (k, s, o, z) for g, k, s, o, z in
            zip(t["strain"], t["kappa"], t["sliding_fraction"], t["max_overlap"], t["contacts_per_particle"])}


def main(root):
    runs = {}
    for name in sorted(os.listdir(root)):
        m = NAME.match(name)
        if m and os.path.exists(os.path.join(root, name, "summary.json")):
            flow, rate, kn, dt, it = m.groups()
            runs[(flow, rate, kn, float(dt), int(it))] = os.path.join(root, name)
    groups = sorted({k[:3] for k in runs}, key=lambda g: (g[0], float(g[1]), float(g[2])))
    print("| flow | rate | kn | dt | kt·M_t·dt | dev. to 0.2, without | with | dev. to 0.4, without | with "
          "| Z, with (reference) | sliding, with (reference) | max overlap, with | solves per step, with |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for g in groups:
        steps = sorted({k[3] for k in runs if k[:3] == g})
        ref = runs.get(g + (steps[0], 0))
        if not ref:
            continue
        b = series(ref)
        for dt in steps[1:]:
            cells = {}
            for it in (0, 8, 5):
                if g + (dt, it) not in runs or it in cells or (it == 5 and 8 in cells):
                    continue
                folder = runs[g + (dt, it)]
                a = series(folder)
                common = [s for s in sorted(a) if s in b and 0 < s <= 0.4 + 1e-9 and b[s][0]]
                dev = [abs(a[s][0] - b[s][0]) / abs(b[s][0]) for s in common]
                early = max(d for s, d in zip(common, dev) if s <= 0.2 + 1e-9)
                summary = json.load(open(os.path.join(folder, "summary.json")))
                solves = (summary.get("direct_solves", 0) + summary.get("pcg_solves", 0)) / summary["steps"]
                cells[0 if it == 0 else 1] = (early, max(dev), sum(a[s][1] for s in common) / len(common),
                                               max(a[s][2] for s in common), solves,
                                               sum(a[s][3] for s in common) / len(common))
            window = [s for s in b if 0 < s <= 0.4 + 1e-9]
            slide_ref = sum(b[s][1] for s in window) / len(window)
            z_ref = sum(b[s][3] for s in window) / len(window)
            pct = lambda c, i: f"{100 * c[i]:.1f} %" if c else "–"  # noqa: E731
            w, n = cells.get(0), cells.get(1)
            spring = float(g[2]) / 2 * M_T * dt
            print(f"| {g[0]} | {g[1]} | {g[2]} | {dt:g} | {spring:.3g} | {pct(w, 0)} | {pct(n, 0)} | {pct(w, 1)} | "
                  f"{pct(n, 1)} | {n[5]:.2f} ({z_ref:.2f}) | {n[2]:.3f} ({slide_ref:.3f}) | {n[3]:.4f} | {n[4]:.2f} |" if n else
                  f"| {g[0]} | {g[1]} | {g[2]} | {dt:g} | {spring:.3g} | {pct(w, 0)} | – | {pct(w, 1)} | – | – | – | – | – |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "runs/stick_slip_error")
