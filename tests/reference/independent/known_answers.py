"""Case evaluators shared by make_known_answers.py and check_monodisperse.py.
They produce dictionaries in the schemas of the existing tests/reference/*.json files."""
import math
import os
import numpy as np

from spec_model import (Params, Cell, kr_map_from_file, pair_update, solve_system, to_output,
                        response, read_conf, pair_coeffs)
from spec_steps import Stepper

HERE = os.path.dirname(os.path.abspath(__file__))
REFDIR = os.path.normpath(os.path.join(HERE, '..'))

L3 = lambda A: [[float(x) for x in row] for row in np.asarray(A)]
RESP = ('kappa', 'lambda0', 'lambda3', 'p')


def setup(conf_path, flow):
    box, X0, rad = read_conf(conf_path)
    cell = Cell(flow, *box)
    X = X0.copy() if flow == 'shear' else kr_map_from_file(X0, *box)
    return X, rad, cell


def species_pair(a, b):
    lo, hi = sorted((a, b))
    name = lambda x: 'small' if abs(x - 1.0) < 1e-12 else ('large' if abs(x - 1.4) < 1e-12 else f'a{x:g}')
    return f'{name(lo)}-{name(hi)}'


def diagnostics(conf_path, params):
    X, rad, cell = setup(conf_path, 'shear')
    T = pair_update(X, rad, cell, params)
    d = dict(tracked_pairs=int(len(T)), lubricated_pairs=int(T.lub.sum()),
             contacts=int(T.contact.sum()),
             contact_number_Z=2.0 * int(T.contact.sum()) / len(rad),
             min_reduced_gap=float(T.h.min()),
             min_positive_reduced_gap=float(T.h[T.h > 0].min()),
             volume=float(cell.volume()))
    by = {}
    for p in np.nonzero(T.contact)[0]:
        k = species_pair(T.ai[p], T.aj[p])
        by[k] = by.get(k, 0) + 1
    d['contacts_by_species_pair'] = by
    ov = -(T.g[T.contact])
    d['max_overlap_over_smaller_radius'] = float(np.max(ov / np.minimum(T.ai, T.aj)[T.contact])) if T.contact.any() else 0.0
    return d


def t0_case(conf_path, flow, rate, params_kw, with_contacts=True):
    X, rad, cell = setup(conf_path, flow)
    P = Params(rate, **params_kw)
    T = pair_update(X, rad, cell, P)
    o = solve_system(T, rad, cell, P)
    tot = to_output(o['total'])
    parts = dict(total=tot, hydrodynamic=to_output(o['hydro']),
                 repulsive=to_output(o['repulsive']), contact=to_output(o['contact']))
    case = dict(flow=flow, rate_epsdot_over_epsdot0=rate,
                stress_over_eta0_epsdot={k: L3(v) for k, v in parts.items()})
    for k in ('total', 'hydrodynamic', 'repulsive', 'contact'):
        if k == 'contact' and not with_contacts:
            continue
        r = response(parts[k], cell)
        case['response_' + k] = {q: float(r[q]) for q in RESP}
    r = response(tot, cell)
    for q in RESP + ('phi_deg', 'sigma_d1d3', 'sigma_d2d3'):
        case[q] = float(r[q])
    case['tolerance_abs'] = 1e-8 * float(np.abs(tot).max())
    if with_contacts:
        case['contact_detail'] = dict(
            note="for information, sub-terms of the contact part (sigma/(eta0 eps_dot)); they add up to 'contact'",
            xF_spring=L3(to_output(o['xF_spring'])),
            xF_dashpot_total_velocities=L3(to_output(o['xF_dashpot'])),
            stresslet_of_contact_driven_velocities=L3(to_output(o['SU_contact'])),
            stresslet_of_velocities_driven_by_springs_only=L3(to_output(o['SU_springs'])),
            stresslet_of_velocities_driven_by_dashpot_affine_terms_only=L3(to_output(o['SU_dashaff'])))
    else:
        del case['stress_over_eta0_epsdot']['contact']
        case['stress_over_eta0_epsdot']['contact'] = L3(np.zeros((3, 3)))
        case['stresslet_all_in_hydro_variant'] = dict(
            note='for information: the split if all stresslets were put in the hydrodynamic group (not the convention)',
            hydrodynamic=L3(to_output(2.0 * cell.E / (6 * math.pi) + o['SU_all'])),
            repulsive_xF_only=L3(to_output(o['xFR'])))
    return case, o


def steps_case(conf_path, flow, protocol, ids, implicit=False, log=None):
    X, rad, cell = setup(conf_path, flow)
    pr = protocol
    P = Params(pr['rate_eps_dot_over_eps_dot0'], kn=pr['kn'], kt=pr['kt'],
               tc=pr['contact_relaxation_time'], mu_s=pr['mu_s'], mu_d=pr['mu_d'],
               delta=pr['lub_regularisation'], hmax=pr['lub_max_gap'],
               lam=pr['repulsion_length'], drag=pr['drag'], implicit=implicit)
    S = Stepper(X, rad, cell, P)
    dt, K = pr['dt'], pr['K']
    outs, corr = [], []
    for k in range(K + 1):
        if k in pr['output_steps']:
            o = S.output_solve()
            row = dict(step=k, strain=round(k * dt, 12))
            for name, key in (('total', 'total'), ('hydro', 'hydro'), ('contact', 'contact'),
                              ('repulsion', 'repulsive')):
                row[name] = L3(to_output(o[key]))
            r = response(to_output(o['total']), S.cell)
            for q in RESP:
                row[q] = float(r[q])
            row.update(n_tracked=o['n_tracked'], n_lubricated=o['n_lub'],
                       n_contacts=o['n_contacts'], n_sliding=o['n_sliding'])
            outs.append(row)
            if log:
                log(f'  {flow} step {k}: kappa {row["kappa"]:.6f} contacts {row["n_contacts"]} sliding {row["n_sliding"]}')
        if k == K:
            break
        o1, o2 = S.step(dt)
        if (k + 1) in pr['output_steps'] and (k + 1) > 0:
            tc = to_output(o2['total'])
            corr.append(dict(step=k + 1, total=L3(tc), kappa=float(response(tc, S.cell)['kappa'])))
    T = S.T
    c = T.contact
    case = dict(flow=flow, outputs=outs, final_Delta=float(S.cell.Delta), final_eps=float(S.cell.eps),
                positions_after_K={str(i): [float(x) for x in S.X[i]] for i in ids},
                positions_after_K_sum=[float(x) for x in S.X.sum(axis=0)],
                positions_after_K_sumsq=float((S.X**2).sum()),
                n_contacts_after_K=int(c.sum()), n_sliding_after_K=int(T.sliding[c].sum()),
                xi_after_K_sum_abs=float(np.abs(T.xi[c]).sum()),
                informative_corrector_stage_stress=corr,
                switching_margins=dict(
                    note=('for information: over every pair update of the run, the smallest |h| (contact '
                          'on/off) and |h - h_max| (lubrication cutoff) met; far above round-off, so the '
                          'discrete contact/lubrication sets are robust'),
                    min_abs_h=S.margin[0], min_abs_h_minus_hmax=S.margin[1]))
    return case, S
