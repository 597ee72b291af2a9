"""Write the bidisperse known-answer files of tests/reference from this independent implementation.

Usage (from anywhere; BLAS on one thread):
  OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1 /usr/bin/python3 make_known_answers.py [all|conf|t0|steps|cluster]...
default 'all' = t0 steps cluster (the configuration file is only rewritten with 'conf').
"""
import json
import math
import os
import sys
import time
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from known_answers import REFDIR, t0_case, steps_case, diagnostics, L3, RESP, species_pair
from spec_model import (Params, Cell, PairTable, pair_update, solve_system, to_output, response,
                        cutoff_radius)
import make_configuration

CONF = 'conf_N400_bidisperse14.txt'
CONF_PATH = os.path.join(REFDIR, CONF)
KW = dict(hmax=0.5, delta=1e-3, lam=0.02, drag=1.0, kn=1e4, kt=5e3, tc=1e-3, mu_s=1.0, mu_d=1.0)
# worst deviations measured by check_monodisperse.py (relative to max|sigma| of each case / in a)
VALIDATION = ('validated on the three monodisperse files: t0 contact-free worst 9.6e-15 and t0 with contacts '
              'worst 4.0e-14 of max|sigma| (tolerance 1e-8); 20 friction steps worst 1.9e-13 of max|sigma| '
              '(stress, response functions; tolerance 1e-8), positions 2.1e-14 a, sum|xi| 2.0e-14 a '
              '(tolerance 1e-10), all pair/contact/sliding counts identical')


def log(s):
    print(s, flush=True)


def dump(obj, name):
    path = os.path.join(REFDIR, name)
    with open(path, 'w') as f:
        json.dump(obj, f, indent=1)
        f.write('\n')
    log(f'wrote {path}')


def conf_facts():
    P = Params(0.05, **KW)
    d = diagnostics(CONF_PATH, P)
    from spec_model import read_conf
    box, X, rad = read_conf(CONF_PATH)
    n1 = int(np.sum(np.abs(rad - 1.0) < 1e-12)); n2 = int(np.sum(np.abs(rad - 1.4) < 1e-12))
    phi = 4 / 3 * math.pi * np.sum(rad**3) / np.prod(box)
    d.update(N=len(rad), N_small_a1=n1, N_large_a1_4=n2, phi=float(phi),
             box=[float(x) for x in box], scale_factor_s=make_configuration_scale())
    return d


def make_configuration_scale():
    with open(CONF_PATH) as f:
        for line in f:
            if 'multiplied by s =' in line:
                return float(line.split('s =')[1].split()[0])
    return None


# ------------------------------------------------------------------------------------------ t0
def make_t0():
    old = json.load(open(os.path.join(REFDIR, 't0_known_answers_contacts.json')))
    d = conf_facts()
    cases = []
    for oc in old['cases']:
        c, _ = t0_case(CONF_PATH, oc['flow'], oc['rate_epsdot_over_epsdot0'], KW, True)
        cases.append(c)
        log(f'  t0 {oc["flow"]} {oc["rate_epsdot_over_epsdot0"]}: kappa {c["kappa"]:.6f}')
    by = d['contacts_by_species_pair']
    model = dict(old['model'])
    model['contacts'] = (f'{d["contacts"]} contacts at t=0 (h <= 0), found already overlapping '
                         f'({", ".join(f"{v} {k}" for k, v in sorted(by.items()))}); min reduced gap '
                         f'{d["min_reduced_gap"]:.7f}; smallest positive gap {d["min_positive_reduced_gap"]:.3g}')
    model['dashpot_affine_torque'] = ('consistent form of section 5.3 (blocks applied to the affine motion); '
                                      'for unequal spheres it differs from the compatibility variant')
    model['rotational_stresslet'] = 'Y^H (section 4.7 / 15 item 2), not the Y^M variant'
    model['radii'] = 'bidisperse 1 and 1.4; resistance functions of section 4.3/4.4 for unequal spheres, r_c = (2 + h_max) abar'
    out = dict(
        description=('Known answers at t=0 (zero strain) WITH contacts for the BIDISPERSE configuration '
                     f'{CONF} (N=400, a2/a1 = 1.4, phi1 = phi2, {d["N_small_a1"]} small + {d["N_large_a1_4"]} large, '
                     f'phi {d["phi"]:.6f}, {d["contacts"]} overlapping pairs), computed from docs/physics.md alone '
                     '(sections 2, 3, 4.1-4.8, 5.1-5.4, 6, 7, 9, 10) by the dense-Cholesky Python implementation in '
                     'tests/reference/independent (no project C++ source read), ' + VALIDATION + '.'),
        configuration=CONF, model=model, units=old['units'], frames=old['frames'],
        stress_split=old['stress_split'],
        tolerance=dict(rule=old['tolerance']['rule'], rtol=1e-8,
                       why=('same as the monodisperse files. This implementation reproduces those to <= 4e-14 '
                            'relative to max|sigma|; the bidisperse system is as well conditioned (smallest '
                            f'positive gap h = {d["min_positive_reduced_gap"]:.3g}, zeta <= '
                            f'{1 / (d["min_positive_reduced_gap"] + 1e-3):.0f}; dashpots zeta_c = 40). Sensitive to '
                            'unequal-sphere choices the monodisperse files cannot see: the Y^H rotational stresslet '
                            '(section 15 item 2; the Y^M variant moves the stress by 5.1e-4 (shear) / 3.2e-4 (extension) of '
                            'max|sigma| at rate 0.05) and the consistent dashpot affine torque (section 15 item 3; the '
                            'compatibility variant moves it by 9.7e-5 / 4.4e-5).')),
        diagnostics=d, cases=cases)
    dump(out, 't0_known_answers_bidisperse.json')


# ------------------------------------------------------------------------------------------ steps
def make_steps():
    old = json.load(open(os.path.join(REFDIR, 'steps_known_answers_friction.json')))
    pr = old['protocol']
    d = conf_facts()
    ids = [0, 1, 2, 100, 250, 399]
    cases = []
    for flow in ('shear', 'extension'):
        t = time.time()
        c, S = steps_case(CONF_PATH, flow, pr, ids, log=log)
        T = S.T
        by = {}
        for p in np.nonzero(T.contact)[0]:
            k = species_pair(T.ai[p], T.aj[p])
            by[k] = by.get(k, 0) + 1
        c['contacts_by_species_pair_after_K'] = by
        c['validation'] = dict(validated=False,
                               note=('no second implementation of the bidisperse case exists yet; this '
                                     'implementation is ' + VALIDATION))
        cases.append(c)
        log(f'  steps {flow}: {time.time() - t:.1f} s')
    protocol = dict(pr)
    protocol['integrator'] = ('predictor-corrector, section 8.3, springs explicit (contact forces from the '
                              'current xi on the right-hand side; no c K term of 8.5), fixed dt; this is what '
                              'steps_known_answers_friction.json encodes')
    out = dict(
        description=('Known answers for time stepping with friction (physics.md 5.2, 8.2, 8.3, 9, 10) for the '
                     f'BIDISPERSE configuration {CONF}, computed from docs/physics.md alone by the Python '
                     'implementation in tests/reference/independent (no project C++ source read), ' + VALIDATION +
                     '. Same protocol as steps_known_answers_friction.json.'),
        configuration=(f'tests/reference/{CONF} (N=400, a2/a1 = 1.4: {d["N_small_a1"]} small, '
                       f'{d["N_large_a1_4"]} large; {d["contacts"]} contacts at t=0; project axes; for extension '
                       'map positions with the fractional map f1 L1(0)+f2 L2(0)+f3 L3 of the +theta* KR cell, as '
                       'in t0_known_answers.json)'),
        units=old['units'], protocol=protocol,
        tolerance=dict(old['tolerance'],
                       justification=('same as the monodisperse file; this implementation reproduces that '
                                      'file to 1.9e-13 (stress) and 2e-14 a (positions)')),
        diagnostics_t0=d, cases=cases)
    dump(out, 'steps_known_answers_friction_bidisperse.json')


# ------------------------------------------------------------------------------------------ cluster
CLUSTER_SEED = 7
CLUSTER_RADII = np.array([1.0, 1.4, 1.0, 1.4, 1.0])


def build_cluster():
    """5 spheres near the box centre; every pair is either lubricated with 0.01 <= h <= 0.3 or
    outside the tracking range; the attempt with the most lubricated pairs is kept."""
    rng = np.random.default_rng(CLUSTER_SEED)
    rad = CLUSTER_RADII
    best = None
    for attempt in range(400):
        X = [np.array([20.0, 20.0, 20.0])]
        ok = True
        for p in range(1, len(rad)):
            placed = False
            for tr in range(200):
                q = rng.integers(0, p)
                v = rng.normal(size=3); v /= np.linalg.norm(v)
                h = rng.uniform(0.01, 0.3)
                x = X[q] + (2 + h) * 0.5 * (rad[p] + rad[q]) * v
                good = True
                for s in range(p):
                    r = np.linalg.norm(x - X[s])
                    hs = r / (0.5 * (rad[p] + rad[s])) - 2
                    rc = cutoff_radius(rad[p], rad[s], 0.5)
                    if not ((0.01 <= hs <= 0.3) or r >= rc * 1.02):
                        good = False
                        break
                if good:
                    X.append(x); placed = True
                    break
            if not placed:
                ok = False
                break
        if not ok:
            continue
        X = np.array(X)
        nl = sum(1 for i in range(5) for j in range(i + 1, 5)
                 if np.linalg.norm(X[j] - X[i]) < cutoff_radius(rad[i], rad[j], 0.5))
        if best is None or nl > best[0]:
            best = (nl, X)
    return best[1], rad


def make_cluster():
    X, rad = build_cluster()
    X = np.round(X, 12)            # printed positions are exact inputs
    cell = Cell('shear', 40.0, 40.0, 40.0)
    P = Params(0.05, **KW)
    T = pair_update(X, rad, cell, P)
    assert not T.contact.any() and T.lub.all()
    o = solve_system(T, rad, cell, P)
    N = len(rad)
    dV = o['dV'].reshape(N, 6)
    V = cell.volume()
    # energy identity of section 13.10 for the strain-driven part (no interparticle forces)
    dVH = o['dVH']
    from spec_model import stresslet_E, stresslet_U, gather12
    lub = np.arange(len(T))
    Ssum = stresslet_E(T, lub, cell.E).sum(0) + stresslet_U(T, lub, gather12(dVH, T.I, T.J)).sum(0)
    n = T.n; En = n @ cell.E.T; nEn = np.einsum('ij,ij->i', n, En)
    EME = np.sum(1.5 * T.zeta * T.coef['XM'].sum(1) * nEn**2
                 + 2 * T.ell * T.coef['YM'].sum(1) * (np.einsum('ij,ij->i', En, En) - nEn**2))
    lhs = float(np.sum(Ssum * cell.E)); rhs = float(EME - dVH @ o['R'] @ dVH)
    pairs = [dict(i=int(T.I[p]), j=int(T.J[p]), r=float(T.r[p]), h=float(T.h[p]),
                  zeta=float(T.zeta[p]), ell=float(T.ell[p]), n=[float(x) for x in T.n[p]],
                  beta=float(T.aj[p] / T.ai[p])) for p in range(len(T))]
    Lm = cell.L
    Uinf = X @ Lm.T
    parts = dict(total=o['total'], hydrodynamic=o['hydro'], repulsive=o['repulsive'], contact=o['contact'])
    out = dict(
        description=('Unit-level known answers: a 5-sphere bidisperse cluster (radii 1 and 1.4) in a 40^3 periodic '
                     'box, simple-shear frame at zero strain (Lees-Edwards, Delta = 0; no pair crosses the boundary), '
                     'no contacts, every tracked pair lubricated with 0.01 <= h <= 0.3, other pairs beyond r_c. '
                     'Full 6N x 6N resistance matrix (drag + lubrication, sections 4.1-4.8), right-hand side '
                     '(strain forces 4.6 + repulsion 6 at rate 0.05), solution and stress split (section 9). '
                     'Computed from docs/physics.md alone by tests/reference/independent, ' + VALIDATION + '.'),
        units=('hydrodynamic units of section 1: a = 1, 6 pi eta0 = 1, gamma_dot = 1 (L = e_x e_y, eps_dot = 1/2), '
               'F_R(0) = 1/rate = 20; resistance entries in 6 pi eta0 a^(1,2,3), forces in F_H, velocities in '
               'a gamma_dot; stress tensors in sigma/(eta0 eps_dot) (= 12 pi sigma_tilde, solvent included in '
               'hydrodynamic/total); particle_stress_sums in F_H a (sum of stresslets and r F dipoles, NOT divided by V, '
               'no solvent)'),
        unknowns_ordering=('per particle, section 4.8: index 6*i + (0,1,2) = dU_x,dU_y,dU_z (non-affine translational '
                           'velocity), 6*i + (3,4,5) = dOmega_x,dOmega_y,dOmega_z (non-affine angular velocity)'),
        model=dict(KW, rate=0.05, repulsion_prefactor='derjaguin (section 6)',
                   rotational_stresslet='Y^H (section 4.7)', tracking_range='r_c = (2 + h_max) abar'),
        box=[40.0, 40.0, 40.0], flow='shear', volume=V,
        radii=[float(a) for a in rad], positions=[[float(x) for x in p] for p in X], pairs=pairs,
        resistance_matrix=[[float(x) for x in row] for row in o['R']],
        rhs_total=[float(x) for x in (o['bH'] + o['bR'] + o['bC'])],
        rhs_strain=[float(x) for x in o['bH']], rhs_repulsion=[float(x) for x in o['bR']],
        solution_nonaffine=[float(x) for x in o['dV']],
        solution_strain_driven=[float(x) for x in o['dVH']],
        solution_repulsion_driven=[float(x) for x in o['dVR']],
        dU=[[float(x) for x in v[:3]] for v in dV], dOmega=[[float(x) for x in v[3:]] for v in dV],
        U_total=[[float(x) for x in u] for u in (Uinf + dV[:, :3])],
        Omega_total=[[float(x) for x in (cell.Om + v[3:])] for v in dV],
        stress_over_eta0_epsdot={k: L3(to_output(v)) for k, v in parts.items()},
        particle_stress_sums=dict(hydrodynamic=L3(V * (o['hydro'] - 2 * cell.E / (6 * math.pi))),
                                  repulsive=L3(V * o['repulsive']), contact=L3(V * o['contact'])),
        response_total={q: float(v) for q, v in response(to_output(o['total']), cell).items()},
        energy_identity_13_10=dict(note='strain-driven part alone: sum (S^E + S^U[dV^H]) : E versus '
                                        'sum E:M:E - dV^H . R . dV^H (hydrodynamic units)',
                                   lhs=lhs, rhs=rhs, difference=lhs - rhs),
        tolerance=dict(rule=('matrix, rhs and solutions: |value - reference| <= 1e-12 * max|entries of that array|; '
                             'stresses: <= 1e-10 * max|particle_stress_sums| per part'),
                       why=('dense symmetric system of size 30, condition number '
                            f'{np.linalg.cond(o["R"]):.3g}; round-off is ~1e-15 relative')))
    dump(out, 'cluster_known_answers_bidisperse.json')
    log(f'  cluster: {len(T)} lubricated pairs, h in [{T.h.min():.4f}, {T.h.max():.4f}], '
        f'energy identity difference {lhs - rhs:.2e} (lhs {lhs:.6e})')


if __name__ == '__main__':
    what = sys.argv[1:] or ['all']
    if 'all' in what:
        what = what + ['t0', 'steps', 'cluster']
    t0 = time.time()
    if 'conf' in what:
        log(str(make_configuration.main(CONF_PATH)))
    if 't0' in what:
        make_t0()
    if 'steps' in what:
        make_steps()
    if 'cluster' in what:
        make_cluster()
    log(f'done in {time.time() - t0:.1f} s')
