"""suspflow_claims: the numbers behind each claim of the paper's section 3.

From the ensemble points of suspflow_analysis (runs grouped over seeds) it forms, per group of
(phi, a2/a1, N) and flow, the figures the docs judge each claim by, so the judgement can be
redone as seeds come in. Nothing here decides a claim: it prints the numbers and their errors.

Errors: the standard error of a point's mean is the sem over seeds where a point has several
runs (not below the runs' block sems / sqrt(M): two seeds can agree by chance), else the run's
own block standard error (which can understate the run-to-run spread).
"Below thickening" means no contact network in either flow: Z < network_z contacts per particle
(NETWORK_Z unless a caller sets it: with converged springs Z falls into two bands, and a
threshold between them separates the frictional network from sparse lubricated contacts).
"""
import math
import os

import numpy as np

from . import analysis as sa

NETWORK_Z = 0.1  # default contacts per particle from which a point counts as thickened (a network)


def sem(point, q):
    """Standard error of the point's mean of q (Point.mean_error; nan where absent)."""
    return point.mean_error(q) if point is not None else math.nan


def _value(point, q):
    return (point.mean(q), sem(point, q)) if point is not None and q in point.stats else (math.nan, math.nan)


def groups(points):
    """{(phi, size_ratio, n): {flow: [points sorted by rate]}}."""
    out = {}
    for p in points:
        if p.flow in ("shear", "extension") and p.rate is not None:
            out.setdefault((p.phi, p.size_ratio, p.n), {}).setdefault(p.flow, []).append(p)
    for flows in out.values():
        for ps in flows.values():
            ps.sort(key=lambda p: p.rate)
    return dict(sorted(out.items(), key=lambda kv: tuple((x is None, x) for x in kv[0])))


def weighted_mean(values, errors):
    """Inverse-variance mean and its error; the plain mean (error nan) if an error is missing."""
    v, e = np.asarray(values, float), np.asarray(errors, float)
    if len(v) == 0:
        return math.nan, math.nan
    if np.all(np.isfinite(e)) and np.all(e > 0):
        w = 1.0 / e**2
        return float(np.sum(w * v) / np.sum(w)), float(1.0 / math.sqrt(np.sum(w)))
    return float(np.mean(v)), math.nan


def thickening(ps, network_z=NETWORK_Z):
    """Lowest-rate kappa, the minimum over rates and its rate, highest-rate kappa, their rise
    (top / minimum) with its significance in combined errors, and the first rate with
    Z >= network_z; None where no point has kappa."""
    kappas = [_value(p, "kappa") for p in ps]
    if not any(math.isfinite(k) for k, _ in kappas):
        return None
    i_min = int(np.nanargmin([k for k, _ in kappas]))
    (k_min, e_min), (k_top, e_top) = kappas[i_min], kappas[-1]
    onset = next((p.rate for p in ps if p.mean("contacts_per_particle") >= network_z), None)
    return {"low": kappas[0], "min": (k_min, e_min), "min_rate": ps[i_min].rate, "top": (k_top, e_top),
            "top_rate": ps[-1].rate, "rise": k_top / k_min, "z": (k_top - k_min) / math.hypot(e_min, e_top),
            "onset": onset}


def ratio_points(shear_ps, ext_ps, below, network_z=NETWORK_Z):
    """[(rate, kappa_ext / kappa_shear, its error)] where both flows are below (below=True) or
    both at or above (below=False) the network threshold."""
    ext_by_rate = {p.rate: p for p in ext_ps}
    out = []
    for s in shear_ps:
        e = ext_by_rate.get(s.rate)
        if e is None or "kappa" not in s.stats or "kappa" not in e.stats:
            continue
        zs, ze = s.mean("contacts_per_particle"), e.mean("contacts_per_particle")
        both_below, both_above = zs < network_z and ze < network_z, zs >= network_z and ze >= network_z
        if not (both_below if below else both_above):
            continue
        (ks, es), (ke, ee) = _value(s, "kappa"), _value(e, "kappa")
        out.append((s.rate, *sa.ratio_with_error(ke, ee, ks, es)))
    return out


def contact_anisotropy(point):
    """Near contacts per particle (the integral of g_c), the second-harmonic anisotropy
    |int g_c e^{2i theta}| / int g_c and its axis (deg in [0, 180)) of g_c averaged over the
    point's runs; None where no run has contact_angles.tsv."""
    paths = [r.path("contact_angles.tsv") for r in point.runs]
    tables = [sa.read_contact_angles(q) for q in paths if os.path.exists(q)]
    tables = [t for t in tables if len(t["theta_deg"])]
    if not tables:
        return None
    theta = np.radians(np.asarray(tables[0]["theta_deg"], float))
    g = np.mean([np.asarray(t["g_c"], float) for t in tables], axis=0)
    dtheta = 2 * math.pi / len(theta)
    total = float(np.sum(g) * dtheta)
    if total <= 0:
        return {"near": 0.0, "anisotropy": math.nan, "axis": math.nan}
    h = np.sum(g * np.exp(2j * theta)) * dtheta
    return {"near": total, "anisotropy": float(abs(h) / total),
            "axis": float(np.degrees(np.angle(h) / 2) % 180.0)}


def _f(x, spec=".3g"):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:{spec}}"


def _pm(v, spec=".3g"):
    m, e = v
    return _f(m, spec) + ("" if math.isnan(e) else f" ± {e:.2g}")


def _name(key):
    phi, ratio, n = key
    return f"phi {_f(phi, 'g')}, a2/a1 {_f(ratio, 'g')}, N {n}"


def _per_flow(gs):
    """(group key, flow, points) with shear before extension."""
    for key, flows in gs.items():
        for flow, ps in sorted(flows.items(), reverse=True):
            yield key, flow, ps


def _per_regime(gs):
    """(group key, flows, below, regime name) for below and above thickening."""
    for key, flows in gs.items():
        for below in (True, False):
            yield key, flows, below, ("below" if below else "above") + " thickening"


def _table(title, columns, rows, note=None):
    head = ["", f"### {title}", ""] + ([note, ""] if note else [])
    return head + ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)] + list(rows)


def _thickening_rows(gs, network_z):
    for key, flow, ps in _per_flow(gs):
        t = thickening(ps, network_z)
        if t is None:
            continue
        yield (f"| {_name(key)} | {flow} | {_pm(t['low'])} | {_pm(t['min'])} ({_f(t['min_rate'], 'g')}) | "
               f"{_pm(t['top'])} ({_f(t['top_rate'], 'g')}) | {_f(t['rise'])} | {_f(t['z'], '.1f')} | "
               f"{_f(t['onset'], 'g') if t['onset'] is not None else 'none'} |")


def _ratio_rows(gs, network_z):
    for key, flows, below, regime in _per_regime(gs):
        rs = ratio_points(flows.get("shear", []), flows.get("extension", []), below, network_z)
        if rs:
            m, e = weighted_mean([r for _, r, _ in rs], [x for _, _, x in rs])
            yield (f"| {_name(key)} | {regime} | {', '.join(_f(r, 'g') for r, _, _ in rs)} | "
                   f"{', '.join(_f(x, '.3f') for _, x, _ in rs)} | {_pm((m, e), '.3f')} | {_f((m - 1) / e, '.1f')} |")


def _order_rows(gs, network_z):
    for key, flows, below, regime in _per_regime(gs):
        cells = []
        for flow in ("shear", "extension"):
            vals = [_value(p, "order") for p in flows.get(flow, [])
                    if "order" in p.stats and (p.mean("contacts_per_particle") < network_z) == below]
            cells.append(_pm(weighted_mean([v for v, _ in vals], [x for _, x in vals]), ".3f") if vals else "–")
        if cells != ["–", "–"]:
            yield f"| {_name(key)} | {regime} | {cells[0]} | {cells[1]} |"


def _angle_rows(gs):
    for key, flow, ps in _per_flow(gs):
        vals = [_value(p, "angle") for p in ps if "angle" in p.stats]
        if vals:
            m, e = weighted_mean([v for v, _ in vals], [x for _, x in vals])
            near = sum(1 for v, x in vals if abs(v) <= 2 * x)
            neg = sum(1 for v, _ in vals if v < 0)
            yield (f"| {_name(key)} | {flow} | {_pm((m, e), '.2f')} | {_f(m / e, '.1f')} | "
                   f"{near} of {len(vals)} | {neg}, {len(vals) - neg} |")


def _pressure_rows(gs, network_z):
    def span(xs):
        return f"{min(xs):.3g}–{max(xs):.3g}" if xs else "–"
    for key, flow, ps in _per_flow(gs):
        pairs = [(p.mean("kappa") / p.mean("pressure"), p.mean("contacts_per_particle") >= network_z)
                 for p in ps if "kappa" in p.stats and "pressure" in p.stats]
        if pairs:
            values = [x for x, _ in pairs]
            yield (f"| {_name(key)} | {flow} | {span([x for x, a in pairs if not a])} | "
                   f"{span([x for x, a in pairs if a])} | {_f(max(values) / min(values))} |")


def _contact_rows(gs):
    for key, flow, ps in _per_flow(gs):
        for p in ps:
            a = contact_anisotropy(p)
            if a is not None:
                yield (f"| {_name(key)} | {flow} | {_f(p.rate, 'g')} | {_f(p.mean('contacts_per_particle'), '.2g')} | "
                       f"{_f(a['near'], '.3g')} | {_f(a['anisotropy'], '.2f')} | {_f(a['axis'], '.0f')} |")


def report(points, network_z=NETWORK_Z):
    """Markdown: one table per claim; a point with Z >= network_z in both flows is above thickening."""
    gs = groups(points)
    out = [f"Groups: {len(gs)}; runs per point: "
           + ", ".join(sorted({str(len(p.runs)) for p in points})) + f". Network: Z >= {network_z:g}."]
    out += _table("Thickening in both flows",
                  ["group", "flow", "kappa at lowest rate", "minimum (rate)", "kappa at highest rate",
                   "top / minimum", "(top - min) / error", "network from rate"], _thickening_rows(gs, network_z))
    out += _table("Flow-type dependence: kappa_ext / kappa_shear",
                  ["group", "regime", "rates", "ratios", "weighted mean", "(mean - 1) / error"], _ratio_rows(gs, network_z))
    out += _table("Shear-induced order: the layer order parameter (systems/microstructure)",
                  ["group", "regime", "order, shear", "order, extension"], _order_rows(gs, network_z))
    out += _table("Reorientation angle (deg)",
                  ["group", "flow", "weighted mean", "(mean) / error", "points within 2 errors of 0",
                   "negative, positive"], _angle_rows(gs))
    out += _table("Pressure against eps_dot kappa: eps_dot kappa / p (p in eta0 eps_dot)",
                  ["group", "flow", "below thickening: min–max", "above: min–max", "all rates: max / min"],
                  _pressure_rows(gs, network_z))
    out += _table("Contact chains to network: g_c(theta)",
                  ["group", "flow", "rate", "Z", "near contacts per particle", "anisotropy", "axis (deg)"],
                  _contact_rows(gs),
                  note="Near contacts per particle (the integral of g_c), and the second-harmonic anisotropy "
                       "of g_c (0 isotropic, 1 all along one axis) with its axis, angle from d1 towards d2.")
    return "\n".join(out)
