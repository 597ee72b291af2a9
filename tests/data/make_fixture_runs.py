#!/usr/bin/python3
"""Writes tests/data/runs/: SYNTHETIC run folders in the format of the suspflow apps, for the
analysis and figure tests (no simulation; the numbers only look plausible).

    /usr/bin/python3 tests/data/make_fixture_runs.py [OUT_DIR]

Deterministic (fixed numpy seed). Contents: shear and extension at phi 0.54, a2/a1 1.4,
N 50, rates 0.005/0.02/0.1, seeds 1 and 2; microstructure files in the seed-1 runs of every
rate and the seed-2 runs of the lowest rate (range 3, bin 0.15, to stay small); one failed
folder (scene.toml, no summary.json); one single-seed run at a2/a1 1.0 in a subfolder
written in the older summary format (no order, no microstructure).
"""
import json
import math
import os
import shutil
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RATES = [0.005, 0.02, 0.1]
N, PHI, FRAMES, STRAIN = 50, 0.54, 40, 10.0
G_BIN, G_RANGE, G_SLICE = 0.15, 3.0, 0.1
rng = np.random.default_rng(20240611)


def scene_text(flow, rate, ratio, seed, folder):
    # Floats with 17 significant digits (0.050000000000000003): the analysis reads any float text.
    return f"""# Resolved scene (synthetic test fixture): the keys the analysis reads.

[run]
flow = "{flow}"
rate = {rate:.17g}
strain = {STRAIN:.1f}

[particles]

[particles.generator]
n = {N}
phi = {PHI:.17g}
size_ratio = {ratio:.1f}
large_volume_fraction = 0.5
aspect = [5.0, 5.0, 1.0]
seed = {seed}

[output]
dir = "{folder}"
interval = 0.01
"""


def model(flow, rate):
    """Smooth synthetic response functions: thickening around rate 0.02, extension stronger."""
    x = (rate / 0.02) ** 2 / (1 + (rate / 0.02) ** 2)
    ext = flow == "extension"
    kappa = (40 + 60 * x) * (1 + 0.3 * x * ext)
    v = {"kappa": kappa, "lambda0": kappa * (0.1 + 0.3 * x), "lambda3": -1 + 2 * x,
         "angle": (-2 + 3 * x) if ext else (-1 + 5 * x), "pressure": kappa * (1.5 if ext else 1.3),
         "kappa_hydro": 20 - 5 * x, "contacts_per_particle": 0.2 + 2.5 * x,
         "sliding_fraction": 0.7 + 0.2 * x, "order": 0.05 + 0.02 * x, "max_overlap": 2e-4 + 2e-3 * x}
    v["kappa_repulsive"] = 5 + 5 * x
    v["kappa_contact"] = kappa - v["kappa_hydro"] - v["kappa_repulsive"]
    if ext:
        v["eta_E"] = 2 * kappa
    else:
        v.update(eta=kappa / 2, N1=1 + 3 * x, N2=-5 - 15 * x)
    return v, x


def summary(flow, rate, old_format):
    means, _ = model(flow, rate)
    s = {"flow": flow, "rate": rate, "n_particles": N,
         "units": "kappa, lambda0, lambda3, eta in eta0; pressure, N1, N2 in eta0 eps_dot; angle in degrees; overlap in a"}
    for q, m in means.items():
        if old_format and q == "order":
            continue
        scale = max(abs(m), 0.5)  # seed-to-seed scatter ~5 %, block sem ~3 %
        s[q] = {"mean": round(m + 0.05 * scale * rng.standard_normal(), 6),
                "sem": round(0.03 * scale * (1 + 0.2 * rng.random()), 6)}
    s.update(max_overlap_whole_run=round(2 * s["max_overlap"]["mean"], 6), averaging_window=[5, 10],
             samples_averaged=501, strain=STRAIN, steps=int(5000 + 2e5 * rate),
             wall_seconds=round(10 + 100 * rng.random(), 3), version="suspflow 0.1.0 (synthetic fixture)")
    if not old_format:
        s["microstructure_frames"] = FRAMES
    return s


def timeseries(flow, rate, rows):
    means, _ = model(flow, rate)
    cols = ["strain", "kappa", "lambda0", "lambda3", "angle_deg", "p"]
    cols += ["eta_E"] if flow == "extension" else ["eta", "N1", "N2"]
    cols += ["kappa_hydro", "kappa_contact", "kappa_repulsive", "Z", "sliding_fraction", "max_overlap", "dt", "order"]
    alias = {"angle_deg": "angle", "p": "pressure", "Z": "contacts_per_particle"}
    lines = [f"# suspflow time series (synthetic test fixture); flow {flow}, rate eps_dot/eps_dot0 = {rate:g}",
             "# units: strain = 2 eps_dot t; kappa, lambda0, lambda3, eta in eta0; p, N1, N2 in eta0 eps_dot; angle in degrees",
             "\t".join(cols)]
    for strain in np.linspace(0, STRAIN, rows):
        row = [strain]
        for c in cols[1:]:
            m = {"dt": 5e-4}.get(c, means.get(alias.get(c, c), 0.0))
            row.append(m * (1 + 0.1 * rng.standard_normal()))
        lines.append("\t".join(f"{v:.6g}" for v in row))
    return "\n".join(lines) + "\n"


def pair_distribution(flow, rate, frame):
    """g(r1, r2) of a dense liquid: empty core, contact peak, anisotropy along the compression
    axis (135 deg in the shear lab frame, d2 = 90 deg in the principal frame)."""
    _, x = model(flow, rate)
    n = int(round(2 * G_RANGE / G_BIN))
    c = -G_RANGE + G_BIN * (np.arange(n) + 0.5)
    r1, r2 = np.meshgrid(c, c)  # row = r2, column = r1
    r, th = np.hypot(r1, r2), np.arctan2(r2, r1)
    axis = math.radians(135 if frame == "lab" else 90)
    shell = 1.5 * np.exp(-(r - 2.1) / 0.6) * np.cos(2 * np.pi * (r - 2.1) / 2.2)
    g = 1 + shell * (1 + (0.2 + 0.6 * x) * np.cos(2 * (th - axis)))
    g = np.where(r < 1.9, 0.0, g) + 0.05 * rng.standard_normal(g.shape)
    header = (f"# g(r1, r2) in the flow-plane slice |r3| < slice, {frame} frame (synthetic test fixture)\n"
              f"# rows: r2 bins ascending from -range; columns: r1 bins ascending; lengths in a\n"
              f"# bin = {G_BIN:g} range = {G_RANGE:g} slice = {G_SLICE:g} frames = {FRAMES}\n")
    return header + "\n".join("\t".join(f"{v:.3f}" for v in row) for row in np.clip(g, 0, None)) + "\n"


def contact_angles(flow, rate):
    """g_c(theta) from the extension axis d1: contacts gather on the compression axis (+-90 deg);
    each pair counted twice, so count(theta) = count(theta + 180)."""
    _, x = model(flow, rate)
    bins, dth = 72, 2 * np.pi / 72
    theta = -177.5 + 5 * np.arange(bins)
    tilt = math.radians(10 * x if flow == "shear" else 0)
    mean = (0.1 + 0.4 * x) * (1 + (0.3 + 0.5 * x) * np.cos(2 * (np.radians(theta) - np.pi / 2 - tilt)))
    half = rng.poisson(mean[:bins // 2] * FRAMES * N * dth)
    count = np.concatenate([half, half])
    g = count / (FRAMES * N * dth)
    lines = ["# g_c(theta): near-contact pair directions, per particle per radian (synthetic test fixture)",
             "# theta from the extension axis d1, bin centres in degrees",
             "theta_deg\tg_c\tcount"]
    lines += [f"{t:g}\t{gv:.6g}\t{cv}" for t, gv, cv in zip(theta, g, count)]
    return "\n".join(lines) + "\n"


def write(folder, name, text):
    with open(os.path.join(folder, name), "w") as f:
        f.write(text)


def main(out):
    if os.path.isdir(out):  # only ever replace a folder this script wrote
        readme = os.path.join(out, "README.md")
        with open(readme) if os.path.exists(readme) else open(os.devnull) as f:
            ours = f.read().startswith("Synthetic fixtures")
        if not ours:
            sys.exit(f"{out} exists and is not a fixture folder written by this script; not touching it")
        shutil.rmtree(out)
    os.makedirs(out)
    write(out, "README.md", "Synthetic fixtures for the figure/analysis tests (tests/python/test_analysis.py), "
          "written by tests/data/make_fixture_runs.py; they will later be replaced by short real runs.\n")
    for flow in ("shear", "extension"):
        for rate in RATES:
            for seed in (1, 2):
                folder = os.path.join(out, f"{flow}_rate{rate:g}_seed{seed}")
                os.makedirs(folder)
                write(folder, "scene.toml", scene_text(flow, rate, 1.4, seed, folder))
                write(folder, "summary.json", json.dumps(summary(flow, rate, False), indent=2) + "\n")
                write(folder, "timeseries.tsv", timeseries(flow, rate, 21))
                if seed == 1 or rate == RATES[0]:
                    write(folder, "pair_distribution_lab.tsv", pair_distribution(flow, rate, "lab"))
                    write(folder, "pair_distribution_principal.tsv", pair_distribution(flow, rate, "principal"))
                    write(folder, "contact_angles.tsv", contact_angles(flow, rate))
    # A run that died: scene and a partial time series, no summary.json.
    folder = os.path.join(out, "extension_rate0.02_seed3")
    os.makedirs(folder)
    write(folder, "scene.toml", scene_text("extension", 0.02, 1.4, 3, folder))
    write(folder, "timeseries.tsv", timeseries("extension", 0.02, 3))
    # A single seed (M = 1) at another size ratio, one level down, older summary format.
    folder = os.path.join(out, "ratio1.0", "shear_rate0.02_seed1")
    os.makedirs(folder)
    write(folder, "scene.toml", scene_text("shear", 0.02, 1.0, 1, folder))
    write(folder, "summary.json", json.dumps(summary("shear", 0.02, True), indent=2) + "\n")
    write(folder, "timeseries.tsv", timeseries("shear", 0.02, 21))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "runs"))
