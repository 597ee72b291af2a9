#!/usr/bin/python3
"""accuracy_trade.py: table and Pareto plot of the speed-accuracy trade.

usage: accuracy_trade.py OUT   (the folder of bench/accuracy_trade.sh)

For each knob setting: cost per unit strain (wall seconds / strain of the trajectory run,
run one at a time on a quiet machine for the published table; steps per unit strain from the longer bias run when
there is one), the trajectory error after the short run (RMS
minimum-image distance of the final positions to those of the reference run, in a), and the
bias of time-averaged kappa against the reference with the combined standard error.
Writes OUT/trade.md and OUT/pareto.png.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def last_frame(path):
    """Positions (N x 3) and lattice (3 x 3, rows = lattice vectors) of the last XYZ frame."""
    with open(path) as f:
        lines = f.read().splitlines()
    k, frame = 0, None
    while k < len(lines):
        n = int(lines[k])
        frame = (lines[k + 1], lines[k + 2:k + 2 + n])
        k += 2 + n
    header, rows = frame
    lattice = header.split('Lattice="')[1].split('"')[0].split()
    lat = np.array([float(x) for x in lattice]).reshape(3, 3)
    pos = np.array([[float(x) for x in r.split()[1:4]] for r in rows])
    return pos, lat


def trajectory_error(run, ref):
    pa, lat = last_frame(os.path.join(run, "snapshots.xyz"))
    pb, _ = last_frame(os.path.join(ref, "snapshots.xyz"))
    d = pa - pb
    frac = d @ np.linalg.inv(lat)           # rows of lat are the lattice vectors
    d = (frac - np.round(frac)) @ lat       # same cell at the same strain: remove whole images
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def summary(run):
    path = os.path.join(run, "summary.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def main(out):
    names = sorted({d.split("_", 1)[1] for d in os.listdir(out)
                    if os.path.isdir(os.path.join(out, d)) and d.split("_", 1)[0] in ("traj", "bias")})
    ref_traj, ref_bias = os.path.join(out, "traj_reference"), os.path.join(out, "bias_reference")
    rb = summary(ref_bias)
    rows = []
    for name in names:
        traj, bias = os.path.join(out, "traj_" + name), os.path.join(out, "bias_" + name)
        st, sb = summary(traj), summary(bias)
        if st is None and sb is None:
            continue
        cost_src, steps_src = st or sb, sb or st
        cost = cost_src["wall_seconds"] / cost_src["strain"]
        steps = steps_src["steps"] / steps_src["strain"]
        err = trajectory_error(traj, ref_traj) if st and name != "reference" else float("nan")
        b = e = k = ke = float("nan")
        if sb:
            k, ke = sb["kappa"]["mean"], sb["kappa"]["sem"]
            if rb and name != "reference":
                b = k - rb["kappa"]["mean"]
                e = math.hypot(ke, rb["kappa"]["sem"])
        rows.append(dict(name=name, cost=cost, steps=steps, err=err, kappa=k, kappa_sem=ke, bias=b, bias_sem=e,
                         overlap=(sb or st).get("max_overlap_whole_run", float("nan"))))
    rows.sort(key=lambda r: r["cost"])

    def fmt(x, spec):
        return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)

    with open(os.path.join(out, "trade.md"), "w") as f:
        f.write("| setting | s per unit strain | steps per unit strain | trajectory error (a) | kappa/eta0 | "
                "bias of kappa | bias / sem | max overlap (a) |\n|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            ratio = r["bias"] / r["bias_sem"] if r["bias_sem"] and not math.isnan(r["bias_sem"]) else float("nan")
            f.write(f"| {r['name']} | {fmt(r['cost'], '.1f')} | {fmt(r['steps'], '.0f')} | {fmt(r['err'], '.2e')} | "
                    f"{fmt(r['kappa'], '.2f')} ± {fmt(r['kappa_sem'], '.2f')} | {fmt(r['bias'], '+.2f')} ± "
                    f"{fmt(r['bias_sem'], '.2f')} | {fmt(ratio, '+.1f')} | {fmt(r['overlap'], '.2e')} |\n")
    print(open(os.path.join(out, "trade.md")).read())

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), dpi=100)
    for ax, key, label in ((axes[0], "err", "trajectory error after the short run (a)"),
                           (axes[1], "bias", "|bias of time-averaged kappa| / eta0")):
        for index, r in enumerate(rows):
            y = abs(r[key]) if not math.isnan(r[key]) else None
            if y is None or r["name"] == "reference":
                continue
            yerr = r["bias_sem"] if key == "bias" else None
            style = dict(marker="*", markersize=14, color="C3") if r["name"] == "default" else dict(marker="o", color="C0")
            ax.errorbar(r["cost"], max(y, 1e-16), yerr=yerr, capsize=3, **style)
            # Staggered labels: several knobs share one error (the time step dominates it).
            ax.annotate(r["name"], (r["cost"], max(y, 1e-16)), fontsize=7, xytext=(3, 3 + 8 * (index % 4)),
                        textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall seconds per unit strain (1 core)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_title("Accuracy against cost (star: defaults)")
    axes[1].set_title("kappa bias, error bars = combined sem")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pareto.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
