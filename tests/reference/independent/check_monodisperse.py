"""Validate this implementation against the three existing monodisperse known-answer files,
each within its own stated tolerance; also a few spec self-checks (physics.md 4.4 table,
13.6 null space, 13.7 two spheres).  Prints the worst deviation per case; exit 1 on failure.

Usage: OPENBLAS_NUM_THREADS=1 python3 check_monodisperse.py [--quick]   (--quick: t0 files only)
"""
import json
import math
import os
import sys
import time
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from known_answers import REFDIR, t0_case, steps_case, RESP
from spec_model import pair_coeffs, Params, Cell, PairTable, solve_system, to_output

FAIL = []
ROWS = []


def report(name, worst, tol, what=''):
    ok = worst <= tol
    ROWS.append((name, worst, tol, ok, what))
    print(f'{"PASS" if ok else "FAIL"}  {name:48s} worst {worst:.3e}  tol {tol:.3e}  {what}', flush=True)
    if not ok:
        FAIL.append(name)


def leaves(a, b, path=''):
    """yield (path, mine, ref) for all numeric leaves of ref found in mine"""
    if isinstance(b, dict):
        for k, v in b.items():
            if k == 'note':
                continue
            yield from leaves(a[k], v, path + '/' + k)
    elif isinstance(b, list):
        for i, v in enumerate(b):
            yield from leaves(a[i], v, path + f'[{i}]')
    elif isinstance(b, (int, float)) and not isinstance(b, bool):
        yield path, a, b


def check_t0(fname, with_contacts):
    ref = json.load(open(os.path.join(REFDIR, fname)))
    conf = os.path.join(REFDIR, ref['configuration'])
    kw = dict(hmax=0.5, delta=1e-3, lam=0.02, drag=1.0, kn=1e4, kt=5e3, tc=1e-3, mu_s=1.0, mu_d=1.0)
    for rc in ref['cases']:
        mine, _ = t0_case(conf, rc['flow'], rc['rate_epsdot_over_epsdot0'], kw, with_contacts)
        tol = rc['tolerance_abs']
        worst, wpath = 0.0, ''
        for path, m, r in leaves(mine, rc):
            if path in ('/rate_epsdot_over_epsdot0', '/tolerance_abs'):
                continue
            d = abs(m - r)
            if path == '/phi_deg':
                d = math.radians(d) * abs(rc['kappa'])   # angle error as a stress-like quantity
            if d > worst:
                worst, wpath = d, path
        report(f'{fname} {rc["flow"]} rate {rc["rate_epsdot_over_epsdot0"]}', worst, tol,
               f'(rel to max|sigma| {worst / (tol / 1e-8):.1e}; at {wpath})')


def check_steps(fname='steps_known_answers_friction.json'):
    ref = json.load(open(os.path.join(REFDIR, fname)))
    conf = os.path.join(REFDIR, 'conf_N500_contacts.txt')
    pr = ref['protocol']
    for rc in ref['cases']:
        ids = [int(i) for i in rc['positions_after_K']]
        mine, S = steps_case(conf, rc['flow'], pr, ids)
        ms_all = []
        worst_s = 0.0
        for ro, mo in zip(rc['outputs'], mine['outputs']):
            assert ro['step'] == mo['step']
            ms = np.abs(np.array(ro['total'])).max()
            for part in ('total', 'hydro', 'contact', 'repulsion'):
                worst_s = max(worst_s, np.abs(np.array(mo[part]) - np.array(ro[part])).max() / ms)
            for q in RESP:
                worst_s = max(worst_s, abs(mo[q] - ro[q]) / max(abs(ro[q]), abs(ro['kappa'])))
            for q in ('n_tracked', 'n_lubricated', 'n_contacts', 'n_sliding'):
                if mo[q] != ro[q]:
                    report(f'{fname} {rc["flow"]} step {ro["step"]} {q}', 1, 0, f'{mo[q]} vs {ro[q]}')
        report(f'{fname} {rc["flow"]} stress/response (rel)', worst_s, 1e-8)
        dp = max(np.abs(np.array(mine['positions_after_K'][k]) - np.array(v)).max()
                 for k, v in rc['positions_after_K'].items())
        dsum = np.abs(np.array(mine['positions_after_K_sum']) - rc['positions_after_K_sum']).max()
        dsq = abs(mine['positions_after_K_sumsq'] - rc['positions_after_K_sumsq'])
        N = len(S.X)
        report(f'{fname} {rc["flow"]} positions after K', dp, 1e-10,
               f'(sum dev {dsum:.1e} tol {N * 1e-10:.0e}; sumsq dev {dsq:.1e})')
        if dsum > N * 1e-10 or dsq > 2e-10 * np.abs(S.X).sum():
            report(f'{fname} {rc["flow"]} position sums', max(dsum / N, dsq / (2 * np.abs(S.X).sum())), 1e-10)
        dxi = abs(mine['xi_after_K_sum_abs'] - rc['xi_after_K_sum_abs'])
        report(f'{fname} {rc["flow"]} xi sum|xi_k| after K', dxi, 1e-10)
        for q in ('n_contacts_after_K', 'n_sliding_after_K'):
            if mine[q] != rc[q]:
                report(f'{fname} {rc["flow"]} {q}', 1, 0, f'{mine[q]} vs {rc[q]}')
        dcell = max(abs(mine['final_Delta'] - rc['final_Delta']), abs(mine['final_eps'] - rc['final_eps']))
        report(f'{fname} {rc["flow"]} final Delta/eps', dcell, 1e-12)
        wc = 0.0
        for ro, mo in zip(rc['informative_corrector_stage_stress'], mine['informative_corrector_stage_stress']):
            ms = np.abs(np.array(ro['total'])).max()
            wc = max(wc, np.abs(np.array(mo['total']) - np.array(ro['total'])).max() / ms)
        report(f'{fname} {rc["flow"]} corrector-stage stress (info, rel)', wc, 1e-8)


def spec_selfchecks():
    table = {  # physics.md 4.4, (1, 1.4)
        'XA': [.283565, -.283565, -.283565, .283565], 'YA': [.197685, -.197685, -.197685, .197685],
        'YB': [-.175, .175, -.299444, .299444], 'YC': [.311111, .108889, .108889, .609778],
        'XG': [.283565, -.283565, .396991, -.396991], 'YG': [.110185, -.110185, .127037, -.127037],
        'YH': [.019444, .245, .190556, .114333], 'XM': [.189043, .264660, .264660, .370525],
        'YM': [.200926, .063519, .063519, .241370]}
    t12 = {'XA': [.270473] * 4, 'YB': [-.171901, .171901, -.230083, .230083],
           'YC': [.290909, .087273, .087273, .418909], 'XG': [.270473, -.270473, .324568, -.324568],
           'YH': [.026446, .186446, .162645, .066645], 'XM': [.180316, .216379, .216379, .259654],
           'YM': [.167092, .045800, .045800, .183489], 'YG': [.096769, -.096769, .104222, -.104222]}
    w = 0.0
    for (aj, tab) in ((1.4, table), (1.2, t12)):
        C = pair_coeffs(1.0, aj)
        for k, v in tab.items():
            mine = C[k]
            ref = np.array(v) if k != 'XA' or aj == 1.4 else np.array([.270473, -.270473, -.270473, .270473])
            w = max(w, np.abs(np.round(mine, 6) - ref).max())
    report('spec 4.4 coefficient table (1,1.2),(1,1.4) to 6 digits', w, 1.5e-6)
    # 13.6 null space: rigid motions of a touching pair, both label orders
    w = 0.0
    for ai, aj in ((1.0, 1.4), (1.4, 1.0), (1.0, 1.0)):
        P = Params(1.0)
        T = PairTable([0], [1], [[ai + aj, 0, 0]], np.array([ai, aj]), P)
        from spec_model import pair_blocks
        Rb = pair_blocks(T, np.array([0]), np.array([1.0]), np.array([1.0]))[0]
        ev = np.linalg.eigvalsh(Rb)
        nzero = int(np.sum(np.abs(ev) < 1e-12 * np.abs(ev).max()))
        w = max(w, abs(nzero - 7))
        C = pair_coeffs(ai, aj)
        rho = ai + aj
        w = max(w, abs(C['XG'][0] + C['XG'][2] - C['XA'][0] * rho),
                abs(2 * (C['YG'][0] + C['YG'][2]) - ai * C['YA'][0] / ai * rho),
                abs(2 * (C['YH'][0] + C['YH'][2]) - C['YB'][1] * rho),
                abs(1.5 * C['XM'].sum() - C['XA'][0] * rho**2),
                abs(2 * C['YM'].sum() + C['YA'][1] * rho**2))
    report('spec 13.6 null space / 4.6 identities (beta 1.4, 1/1.4, 1)', w, 1e-12)
    # 13.7 two equal spheres on the extension axis, h = 0.01, no images (huge box)
    P = Params(1e30)          # repulsion off (F_R -> 0)
    cell = Cell('extension', 1e4, 1e4, 1e4)
    T = PairTable([0], [1], [[2.01, 0, 0]], np.array([1.0, 1.0]), P)
    o = solve_system(T, np.array([1.0, 1.0]), cell, P)
    X = 1 / (4 * (0.01 + 1e-3))
    u = 2 * X * 0.5 / (1 + 2 * X)
    w = max(abs(o['dV'][0] - u), abs(o['dV'][6] + u), abs(u - 0.4892367906))
    report('spec 13.7 two spheres on the extension axis', w, 1e-10)


def bidisperse_selfchecks():
    """13.13 label swap (reverse the particle order: every pair swaps i and j, beta -> 1/beta) on
    the bidisperse configuration with contacts, and 13.12 KR minimum image vs brute force."""
    from known_answers import setup
    from spec_model import pair_update, EPS_P
    conf = os.path.join(REFDIR, 'conf_N400_bidisperse14.txt')
    if not os.path.exists(conf):
        return
    for flow in ('shear', 'extension'):
        X, rad, cell = setup(conf, flow)
        P = Params(0.05)
        outs = []
        for perm in (np.arange(len(rad)), np.arange(len(rad))[::-1]):
            T = pair_update(X[perm], rad[perm], cell, P)
            outs.append(solve_system(T, rad[perm], cell, P))
        ms = np.abs(outs[0]['total']).max()
        w = max(np.abs(outs[0][k] - outs[1][k]).max() for k in ('total', 'hydro', 'repulsive', 'contact')) / ms
        report(f'bidisperse {flow}: label swap (13.13), rel', w, 1e-12)
    X, rad, cell = setup(conf, 'extension')
    rng = np.random.default_rng(3)
    w = 0.0
    for eps in np.linspace(0, EPS_P, 9):
        cell.eps = eps
        B = cell.basis()
        d = rng.uniform(-1.5, 1.5, size=(4000, 3)) @ B.T
        r = cell.min_image(d)
        cand = []
        for m1 in range(-3, 4):
            for m2 in range(-3, 4):
                for m3 in (-2, -1, 0, 1, 2):
                    cand.append(d + np.array([m1, m2, m3]) @ B.T)
        nb = np.min([np.linalg.norm(c, axis=1) for c in cand], axis=0)
        nr = np.linalg.norm(r, axis=1)
        sel = nb < 0.45 * cell.Lx
        w = max(w, np.abs(nr[sel] - nb[sel]).max())
    report('KR minimum image vs brute force (r < 0.45 L), bidisperse box', w, 1e-12)


if __name__ == '__main__':
    t = time.time()
    spec_selfchecks()
    bidisperse_selfchecks()
    check_t0('t0_known_answers.json', with_contacts=False)
    check_t0('t0_known_answers_contacts.json', with_contacts=True)
    if '--quick' not in sys.argv:
        check_steps()
    print(f'{len(ROWS)} checks, {len(FAIL)} failed, {time.time() - t:.1f} s')
    sys.exit(1 if FAIL else 0)
