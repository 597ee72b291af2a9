#!/usr/bin/python3
"""The step of a Brownian suspension at rest, halved: g(r) of 100 spheres at phi 0.3 with full
lubrication (the scene of tests/systems/brownian_equilibrium_test.cpp) through the app, at
numerics.fixed_dt = 1e-4 and 5e-5, from the same start and the same time.

    scripts/brownian_equilibrium_dt.py --bin build/apps --out /tmp/equilibrium_dt [--time 4] [--dt 1e-4 5e-5]

prints, per step, g over the first shell r in [2.1, 2.3) and over [2.5, 2.7) with the standard
error of ten blocks (docs/physics.md 16): the pairs in the shell over the ideal gas's (the test
averages its bins of 0.05 instead, which weighs the shell's inner half more)."""
import argparse
import pathlib
import subprocess

import numpy as np

SCENE = """[run]
flow = "shear"
rate = 0
strain = {time}
[particles.generator]
n = 100
phi = 0.3
aspect = [1, 1, 1]
seed = 4
[physics]
brownian = true
brownian_seed = {seed}
repulsion_length = 0.05
repulsion_strength = 800
mu = 0
kn = 1e4
contact_relaxation_time = 0
[numerics]
fixed_dt = {dt}
solver_tolerance = 1e-6
threads = 1
[output]
dir = "{dir}"
overwrite = true
interval = 0.002
snapshot_interval = 0.002
microstructure = false
checkpoint_interval = 0
"""


def frames(path):
    """Positions and the cubic cell's side of every extended-XYZ frame."""
    lines = pathlib.Path(path).read_text().splitlines()
    k = 0
    while k < len(lines):
        n = int(lines[k])
        lattice = lines[k + 1].split('Lattice="')[1].split('"')[0].split()
        side = float(lattice[0])
        x = np.array([[float(v) for v in line.split()[1:4]] for line in lines[k + 2:k + 2 + n]])
        yield x, side
        k += n + 2


def shell_g(x, side, lo, hi):
    d = x[None, :, :] - x[:, None, :]
    d -= side * np.round(d / side)
    r = np.sqrt((d ** 2).sum(axis=2))[np.triu_indices(len(x), 1)]
    n = len(x)
    ideal = 0.5 * n * (n - 1) / side ** 3 * 4 / 3 * np.pi * (hi ** 3 - lo ** 3)
    return ((r >= lo) & (r < hi)).sum() / ideal


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--time", type=float, default=4.0)
    ap.add_argument("--dt", type=float, nargs="+", default=[1e-4, 5e-5])
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"| dt | g over [2.1, 2.3) | g over [2.5, 2.7) | frames |\n|---|---|---|---|")
    for dt in a.dt:
        folder = out / f"dt{dt:g}"
        scene = out / f"dt{dt:g}.toml"
        scene.write_text(SCENE.format(time=a.time, seed=3, dt=dt, dir=folder))
        subprocess.run([f"{a.bin}/suspflow-shear", str(scene)], check=True, stdout=subprocess.DEVNULL)
        skip = int(0.1 * a.time / 0.002)   # the first tenth relaxes the generated start
        values = np.array([(shell_g(x, s, 2.1, 2.3), shell_g(x, s, 2.5, 2.7))
                           for k, (x, s) in enumerate(frames(folder / "snapshots.xyz")) if k >= skip])
        blocks = np.array([b.mean(axis=0) for b in np.array_split(values, 10)])
        mean, err = blocks.mean(axis=0), blocks.std(axis=0, ddof=1) / np.sqrt(10)
        print(f"| {dt:g} | {mean[0]:.3f} ± {err[0]:.3f} | {mean[1]:.3f} ± {err[1]:.3f} | {len(values)} |")


if __name__ == "__main__":
    main()
