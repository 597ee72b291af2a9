"""Bidisperse N=400, a2/a1 = 1.4, phi1 = phi2 configuration with a few overlapping pairs.

Procedure (own generator, in the spirit of physics.md section 12):
 1. N1 = round(N b^3/(1+b^3)) small (a=1), N2 = N - N1 large (a=1.4); cubic box at phi0.
 2. Centres uniform at random (numpy default_rng(SEED)).
 3. Radii inflated by 1 %; overdamped soft-sphere relaxation (harmonic springs, drag ~ radius,
    displacement per step <= 5e-3 a, periodic cubic box) until the minimum reduced gap w.r.t. the
    inflated radii is >= -0.01 (physics.md 12), so every true reduced gap is >= 0.0099.
 4. Positions and box multiplied by a uniform factor s < 1 (radii kept), chosen as the
    largest s in a fine scan giving at least TARGET contacts (h <= 0), as conf_N500_contacts.txt
    was made from conf_N500_phi054.txt.
Usage: python3 make_configuration.py [out_path]
"""
import sys, os, math
import numpy as np
from scipy.spatial import cKDTree

N = 400
BETA = 1.4
SEED = 20240614
PHI0 = 0.537
INFL = 1.01
TARGET = 100


def species_counts(n=N, b=BETA):
    n1 = int(round(n * b**3 / (1 + b**3)))
    return n1, n - n1


def energy_grad(x, rad, Lb):
    X = x.reshape(-1, 3) % Lb
    tree = cKDTree(X, boxsize=Lb)
    pairs = tree.query_pairs(2 * rad.max(), output_type='ndarray')
    if len(pairs) == 0:
        return 0.0, np.zeros_like(x)
    i, j = pairs[:, 0], pairs[:, 1]
    d = X[j] - X[i]
    d -= Lb * np.round(d / Lb)
    r = np.linalg.norm(d, axis=1)
    s = rad[i] + rad[j]
    ov = s - r
    m = ov > 0
    i, j, d, r, ov = i[m], j[m], d[m], r[m], ov[m]
    E = 0.5 * np.sum(ov**2)
    f = (ov / r)[:, None] * d          # dE/dx_j = -ov * d/r
    G = np.zeros_like(X)
    np.add.at(G, i, f)
    np.add.at(G, j, -f)
    return E, G.ravel()


def min_inflated_gap(X, radi, Lb):
    tree = cKDTree(X, boxsize=Lb)
    pairs = tree.query_pairs(2 * radi.max(), output_type='ndarray')
    i, j = pairs[:, 0], pairs[:, 1]
    d = X[j] - X[i]
    d -= Lb * np.round(d / Lb)
    r = np.linalg.norm(d, axis=1)
    return np.min(r / (0.5 * (radi[i] + radi[j])) - 2.0)


def generate():
    """physics.md section 12: random centres, radii inflated by 1 %, overdamped soft-sphere
    relaxation (harmonic springs, Stokes drag ~ radius, displacement per step <= 5e-3 a) until
    the minimum reduced gap w.r.t. the inflated radii is >= -0.01; then radii restored."""
    n1, n2 = species_counts()
    rad = np.concatenate([np.ones(n1), np.full(n2, BETA)])
    rng = np.random.default_rng(SEED)
    rad = rad[rng.permutation(N)]      # mix species along the particle index
    Vp = 4.0 / 3.0 * math.pi * np.sum(rad**3)
    Lb = (Vp / PHI0) ** (1.0 / 3.0)
    X = rng.uniform(0.0, Lb, size=(N, 3))
    radi = rad * INFL
    nstep = 0
    while True:
        if min_inflated_gap(X, radi, Lb) >= -0.01:
            break
        E, G = energy_grad(X.ravel(), radi, Lb)
        v = -G.reshape(-1, 3) / rad[:, None]            # overdamped: drag ~ radius
        vmax = np.max(np.linalg.norm(v, axis=1))
        dt = min(0.5, 5e-3 / vmax)
        X = (X + dt * v) % Lb
        nstep += 1
    generate.nstep = nstep
    return X, rad, Lb


def reduced_gaps(X, rad, Lb, rmax=3.6):
    tree = cKDTree(X, boxsize=Lb)
    pairs = tree.query_pairs(rmax, output_type='ndarray')
    i, j = pairs[:, 0], pairs[:, 1]
    d = X[j] - X[i]
    d -= Lb * np.round(d / Lb)
    r = np.linalg.norm(d, axis=1)
    abar = 0.5 * (rad[i] + rad[j])
    return i, j, r / abar - 2.0, abar


def choose_scale(X, rad, Lb):
    i, j, h0, abar = reduced_gaps(X, rad, Lb)
    best = None
    for s in np.arange(0.99800, 0.98800, -0.00005):
        h = (2 + h0) * s - 2
        nc = int(np.sum(h <= 0))
        if nc >= TARGET:
            best = round(float(s), 5)
            break
    return best


def main(out):
    X, rad, Lb = generate()
    i, j, h0, abar = reduced_gaps(X, rad, Lb)
    s = choose_scale(X, rad, Lb)
    Xs, Ls = X * s, Lb * s
    i, j, h, abar = reduced_gaps(Xs, rad, Ls)
    con = h <= 0
    kinds = {}
    for a, b in zip(rad[i[con]], rad[j[con]]):
        k = {2.0: 'small-small', 2.4: 'small-large', 2.8: 'large-large'}[round(a + b, 6)]
        kinds[k] = kinds.get(k, 0) + 1
    ov_rel = (-(h * abar) / np.minimum(rad[i], rad[j]))[con]
    n1, n2 = species_counts()
    phi = 4 / 3 * math.pi * np.sum(rad**3) / Ls**3
    info = dict(N1=n1, N2=n2, s=s, L=Ls, L0=Lb, phi0=PHI0, phi=phi, ncontacts=int(con.sum()),
                kinds=kinds, hmin0=float(h0.min()), hmin=float(h.min()),
                max_overlap_rel_min_radius=float(ov_rel.max()),
                min_pos_gap=float(h[h > 0].min()))
    hdr = [
        f"# N=400 bidisperse spheres, a2/a1 = 1.4, equal volume fractions phi1 = phi2: N1 = {n1} small (radius 1 = a),",
        f"# N2 = {n2} large (radius 1.4); volume fraction {phi:.6f}; cubic box (Lx = Ly = Lz); {info['ncontacts']} overlapping pairs at t=0",
        f"# (h <= 0; {kinds.get('small-small', 0)} small-small, {kinds.get('small-large', 0)} small-large, {kinds.get('large-large', 0)} large-large), min reduced gap {h.min():.6f}",
        f"# (max overlap {100 * info['max_overlap_rel_min_radius']:.3f}% of the smaller radius of the pair).",
        f"# Made by tests/reference/independent/make_configuration.py (seed {SEED}): uniform random centres in a cubic",
        f"# box at phi0 = {PHI0}, radii inflated by {INFL}, overdamped soft-sphere relaxation until min inflated gap >= -0.01",
        f"# (min true reduced gap {h0.min():.6f}), then all positions and the box multiplied by s = {s} (radii kept).",
        "# Axes: x flow/extension, y gradient (shear) / compression (extension), z vorticity/neutral. Lengths in units of a.",
        "# line after the comments: Lx Ly Lz; then one line per particle: x y z radius",
    ]
    with open(out, 'w') as f:
        f.write('\n'.join(hdr) + '\n')
        f.write(f"{Ls!r} {Ls!r} {Ls!r}\n")
        for p in range(N):
            f.write(f"{Xs[p, 0]!r} {Xs[p, 1]!r} {Xs[p, 2]!r} {rad[p]:g}\n")
    return info


if __name__ == '__main__':
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, '..', 'conf_N400_bidisperse14.txt')
    print(main(out))
