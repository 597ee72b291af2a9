#!/usr/bin/python3
"""figures.py: the paper's figures from suspflow run folders (ensembles over seeds).

    /usr/bin/python3 scripts/figures.py --out DIR RUN_DIR_OR_ROOT...

Writes kappa_vs_rate, trouton_like_ratio, pressure_ratios_extension, angle_vs_rate, gr_maps,
contact_angles_polar, contact_anisotropy, response_vs_beta3 and flow_curve (.png, fixed pixel sizes, see SIZES).
A series is a (phi, a2/a1) pair, and N too where the runs given hold several sizes, so that N = 500
and N = 2000 stand side by side. Error bars: std over the runs
of a point (the run's own block sem when there is a single run). A figure whose data are
missing is skipped with a note; an unreadable file is reported and makes the exit status 2.
"""
import argparse
import math
import os
import sys

from . import analysis as sa  # noqa: E402
from . import claims as suspflow_claims  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use("Agg")  # files only; no display on the campaign machines
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import LogFormatter, MaxNLocator, NullFormatter  # noqa: E402
import numpy as np  # noqa: E402

DPI = 100
# Figure sizes in inches; at DPI these are the pixel sizes the tests check.
SIZES = {"kappa_vs_rate": (6.4, 4.8), "trouton_like_ratio": (6.4, 4.8),
         "pressure_ratios_extension": (6.4, 4.8), "angle_vs_rate": (6.4, 4.8),
         "gr_maps": (8.0, 7.0), "contact_angles_polar": (9.0, 4.8), "contact_anisotropy": (9.0, 4.8),
         "response_vs_beta3": (12.0, 7.0), "flow_curve": (11.0, 4.8)}
RATE_LABEL = r"$\dot\varepsilon/\dot\varepsilon_0$"
# Shear: open symbols, dashed; extension: filled symbols, solid.
FLOW_STYLE = {"shear": dict(linestyle="--", mfc="none"), "extension": dict(linestyle="-")}


class Missing(Exception):
    """The data a figure needs are absent: skip it with a note."""


def series_key(p, with_n):
    """The series of a point: (phi, size_ratio), with N where the figure holds several sizes."""
    return (p.phi, p.size_ratio, p.n) if with_n else (p.phi, p.size_ratio)


def in_series(p, key):
    return series_key(p, len(key) == 3) == key


def series_of(points):
    """The series, each with its colour: (phi, size_ratio), and N too where the points hold
    runs of several sizes (N = 500 and 2000 side by side)."""
    with_n = len({p.n for p in points}) > 1
    keys = sorted({series_key(p, with_n) for p in points}, key=lambda k: tuple((x is None, x) for x in k))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {k: colours[i % len(colours)] for i, k in enumerate(keys)}


def series_label(key):
    phi, ratio = (("?" if x is None else f"{x:g}") for x in key[:2])
    size = f", N = {key[2]}" if len(key) == 3 and key[2] is not None else ""
    return rf"$\phi$ = {phi}, $a_2/a_1$ = {ratio}{size}"


def curve(points, flow, series, q):
    """Rates, means and error bars of q along one series of one flow, by rate."""
    pts = sorted((p for p in points if p.flow == flow and in_series(p, series)
                  and q in p.stats and p.rate is not None), key=lambda p: p.rate)
    return (np.array([p.rate for p in pts]), np.array([p.mean(q) for p in pts]),
            np.array([p.error(q) for p in pts]))


def legend(ax, colours, flows, loc="best"):
    """One entry per series colour and one per flow style, so that neither list multiplies."""
    handles = [Line2D([], [], color=c, marker="o", linestyle="-", label=series_label(k)) for k, c in colours.items()]
    handles += [Line2D([], [], color="k", marker="o", label=f, **FLOW_STYLE[f]) for f in flows]
    ax.legend(handles=handles, loc=loc, fontsize="small")


class PlainLogFormatter(LogFormatter):
    """LogFormatter's choice of which ticks get a label, written plainly (0.005, 60)."""

    def __call__(self, x, pos=None):
        return f"{x:g}" if super().__call__(x, pos) else ""


def log_axis(ax, which="x"):
    """Log scale with plain tick labels (0.005, 0.01, 40, 60), minor ones too over short ranges."""
    (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    axis = ax.xaxis if which == "x" else ax.yaxis
    axis.set_major_formatter(PlainLogFormatter())
    axis.set_minor_formatter(PlainLogFormatter(labelOnlyBase=False, minor_thresholds=(2, 0.5)))


def new_figure(name, **kw):
    return plt.subplots(figsize=SIZES[name], dpi=DPI, layout="constrained", **kw)


def finish_rate_plot(fig, ax, drawn, missing, out, name, ylabel, title):
    """Log rate axis, labels, legend and save; Missing when nothing was drawn."""
    if not drawn:
        plt.close(fig)
        raise Missing(missing)
    log_axis(ax, "x")
    ax.set(xlabel=RATE_LABEL, ylabel=ylabel, title=title)
    ax.legend(fontsize="small")
    return save(fig, out, name)


def save(fig, out, name):
    path = os.path.join(out, name + ".png")
    fig.savefig(path, dpi=DPI)  # no bbox_inches="tight": it would change the pixel size
    plt.close(fig)
    return path


def per_flow_plot(points, out, name, q, ylabel, title, logy):
    """q against rate, both flows, one colour per series."""
    colours = series_of(points)
    fig, ax = new_figure(name)
    flows = []
    for flow in ("shear", "extension"):
        for key, colour in colours.items():
            x, y, e = curve(points, flow, key, q)
            if len(x):
                ax.errorbar(x, y, yerr=e, marker="o", color=colour, capsize=3, **FLOW_STYLE[flow])
                flows += [flow] if flow not in flows else []
    if not flows:
        plt.close(fig)
        raise Missing(f"no run has {q}")
    log_axis(ax, "x")
    if logy:
        log_axis(ax, "y")
    else:
        ax.axhline(0, color="grey", linewidth=0.8)
    ax.set(xlabel=RATE_LABEL, ylabel=ylabel, title=title)
    legend(ax, colours, flows)
    return save(fig, out, name)


def kappa_vs_rate(points, out):
    return per_flow_plot(points, out, "kappa_vs_rate", "kappa", r"$\kappa/\eta_0$",
                         "Viscosity against rate (bars: std over seeds; one run: sem)", logy=True)


def angle_vs_rate(points, out):
    return per_flow_plot(points, out, "angle_vs_rate", "angle", "reorientation angle (deg)",
                         "Reorientation angle of the stress against rate", logy=False)


def trouton_like_ratio(points, out):
    colours = series_of(points)
    fig, ax = new_figure("trouton_like_ratio")
    drawn = {}
    for key, colour in colours.items():
        xs, ys, es = curve(points, "shear", key, "kappa")
        xe, ye, ee = curve(points, "extension", key, "kappa")
        common = sorted(set(xs) & set(xe))
        if not common:
            continue
        s = np.array([np.flatnonzero(xs == r)[0] for r in common])
        e = np.array([np.flatnonzero(xe == r)[0] for r in common])
        ratio = ye[e] / ys[s]
        # Independent runs of the two flows: relative errors add in quadrature.
        err = ratio * np.hypot(ee[e] / ye[e], es[s] / ys[s])
        ax.errorbar(common, ratio, yerr=err, marker="o", color=colour, capsize=3, label=series_label(key))
        drawn[key] = colour
    if drawn:
        ax.axhline(1, color="grey", linewidth=0.8, linestyle=":")
    return finish_rate_plot(fig, ax, drawn, "no rate has kappa in both flows", out, "trouton_like_ratio",
                            r"$\kappa_{\rm ext}/\kappa_{\rm shear}$", "Extension over shear viscosity at equal rate")


def ratio_over_runs(point, num, den):
    """Mean and error of num/den formed run by run (kappa and p of one run are correlated):
    std over runs; for one run the two block sems in quadrature."""
    pairs = [(a, b) for a, b in ((r.value(num), r.value(den)) for r in point.runs) if a and b and b[0]]
    if not pairs:
        return math.nan, math.nan
    values = [a[0] / b[0] for a, b in pairs]
    if len(values) > 1:
        return float(np.mean(values)), float(np.std(values, ddof=1))
    (a, sem_a), (b, sem_b) = pairs[0]
    return values[0], abs(values[0]) * math.hypot(sem_a / a if a else 0, sem_b / b)


def pressure_ratios_extension(points, out):
    colours = series_of(points)
    fig, ax = new_figure("pressure_ratios_extension")
    drawn = {}
    for key, colour in colours.items():
        pts = sorted((p for p in points if p.flow == "extension" and in_series(p, key)
                      and p.rate is not None), key=lambda p: p.rate)
        # summary.json: kappa, lambda0 in eta0, p in eta0 eps_dot, so eps_dot kappa/p = kappa/p.
        for q, marker, name in (("kappa", "o", r"$\dot\varepsilon\kappa/p$"),
                                ("lambda0", "^", r"$\dot\varepsilon\lambda_0/p$")):
            rows = [(p.rate, *ratio_over_runs(p, q, "pressure")) for p in pts]
            rows = [r for r in rows if not math.isnan(r[1])]
            if rows:
                x, y, e = map(np.array, zip(*rows))
                ax.errorbar(x, y, yerr=e, marker=marker, color=colour, capsize=3,
                            label=f"{name}, {series_label(key)}")
                drawn[key] = colour
    return finish_rate_plot(fig, ax, drawn, "no extension run has kappa or lambda0 together with pressure", out,
                            "pressure_ratios_extension",
                            r"$\dot\varepsilon\kappa/p$,  $\dot\varepsilon\lambda_0/p$  (dimensionless)",
                            "Planar extension: viscosities over the pressure")


def with_file(points, flow, filename):
    """Points of one flow that have filename in some run, all from the series that has the
    most such points (one series per column keeps a grid readable)."""
    pts = [p for p in points if p.flow == flow and p.rate is not None
           and any(os.path.exists(r.path(filename)) for r in p.runs)]
    if not pts:
        return []
    with_n = len({p.n for p in points}) > 1
    counts = {}
    for p in pts:
        counts[series_key(p, with_n)] = counts.get(series_key(p, with_n), 0) + 1
    best = max(sorted(counts, key=lambda k: tuple((x is None, x) for x in k)), key=lambda k: counts[k])
    return sorted((p for p in pts if in_series(p, best)), key=lambda p: p.rate)


def read_runs(point, filename, reader):
    """filename read in every run of the point that has it; the callers average these
    element-wise (runs of one point have equal frame counts)."""
    items = [reader(r.path(filename)) for r in point.runs if os.path.exists(r.path(filename))]
    return items, len(items)


GR_FRAMES = {"shear": ("pair_distribution_lab.tsv", r"$r_1/a$ ($x$, flow)", r"$r_2/a$ ($y$, gradient)"),
             "extension": ("pair_distribution_principal.tsv", r"$r_1/a$ ($\hat d_1$, extension)",
                           r"$r_2/a$ ($\hat d_2$, compression)")}


def gr_maps(points, out):
    panels = []  # (flow, row, point, meta, mean g over runs, runs)
    for flow, (filename, _, _) in GR_FRAMES.items():
        pts = with_file(points, flow, filename)
        chosen = pts[:1] + pts[-1:] if len(pts) > 1 else pts  # lowest and highest rate
        for row, p in enumerate(chosen):
            items, m = read_runs(p, filename, sa.read_pair_distribution)
            shapes = {g.shape for _, g in items}
            if len(shapes) > 1:
                raise sa.AnalysisError(f"{filename} of the runs {', '.join(r.folder for r in p.runs)} differ in shape")
            panels.append((flow, row, p, items[0][0], np.mean([g for _, g in items], axis=0), m))
    if not panels:
        raise Missing("no run has pair_distribution_lab.tsv (shear) or pair_distribution_principal.tsv (extension)")
    flows = [f for f in GR_FRAMES if any(pn[0] == f for pn in panels)]
    nrows = max(pn[1] for pn in panels) + 1
    fig, axes = new_figure("gr_maps", nrows=nrows, ncols=len(flows), squeeze=False)
    # Shared colour scale; the contact peak is clipped at the 99th percentile (extend="max").
    vmax = float(np.percentile(np.concatenate([pn[4].ravel() for pn in panels]), 99))
    with_n = len({p.n for p in points}) > 1
    series = {series_key(pn[2], with_n) for pn in panels}
    for ax in axes.ravel():
        ax.set_visible(False)
    for flow, row, p, meta, g, m in panels:
        ax = axes[row, flows.index(flow)]
        ax.set_visible(True)
        edges = -meta["range"] + meta["bin"] * np.arange(g.shape[0] + 1)
        mesh = ax.pcolormesh(edges, edges, g, vmin=0, vmax=vmax, cmap="viridis", shading="flat")
        ax.set_aspect("equal")
        _, xlabel, ylabel = GR_FRAMES[flow]
        title = f"{flow}, {RATE_LABEL} = {p.rate:g} ({m} run{'s' if m > 1 else ''})"
        if len(series) > 1:  # the two flows' maps come from different series
            title += "\n" + series_label(series_key(p, with_n))
        ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    slice_ = panels[0][3].get("slice")
    fig.suptitle(r"$g(r_1, r_2)$ in the flow plane" + (rf", $|r_3| < {slice_:g}a$" if slice_ else "")
                 + (f"; {series_label(next(iter(series)))}" if len(series) == 1 else ""))
    fig.colorbar(mesh, ax=axes, extend="max", label=r"$g(r_1, r_2)$", shrink=0.8 if nrows > 1 else 0.5)
    return save(fig, out, "gr_maps")


def contact_angles_polar(points, out):
    found = {f: with_file(points, f, "contact_angles.tsv") for f in ("shear", "extension")}
    if not any(found.values()):
        raise Missing("no run has contact_angles.tsv")
    fig, axes = new_figure("contact_angles_polar", ncols=2, subplot_kw={"projection": "polar"})
    for ax, (flow, pts) in zip(axes, found.items()):
        with_n = len({p.n for p in points}) > 1
        ax.set_title(flow + (f"\n{series_label(series_key(pts[0], with_n))}" if pts else " (no data)"),
                     pad=12, fontsize="medium")
        cmap = plt.get_cmap("viridis")
        for i, p in enumerate(pts):
            items, m = read_runs(p, "contact_angles.tsv", sa.read_contact_angles)
            theta = np.radians(items[0]["theta_deg"])
            g = np.mean([it["g_c"] for it in items], axis=0)
            colour = cmap(i / max(len(pts) - 1, 1) * 0.9)
            # Close the curve: repeat the first bin after the last.
            ax.plot(np.append(theta, theta[0]), np.append(g, g[0]), color=colour,
                    label=f"{RATE_LABEL} = {p.rate:g}")
        if pts:
            ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small")
        ax.tick_params(labelsize="small")
        ax.set_rlabel_position(10)  # radial labels near 0 deg, away from the compression lobes
        ax.yaxis.set_major_locator(MaxNLocator(4))  # few radial labels: they share the 10 deg ray
    fig.suptitle(r"Near-contact pairs $g_c(\theta)$ (per particle per radian), "
                 r"$\theta$ from the extension axis $\hat d_1$")
    return save(fig, out, "contact_angles_polar")


def contact_anisotropy(points, out):
    """Chains to network: the second-harmonic anisotropy of g_c and the near contacts per
    particle against rate (suspflow_claims.contact_anisotropy; g_c averaged over the seeds)."""
    colours = series_of(points)
    fig, (ax_a, ax_n) = new_figure("contact_anisotropy", ncols=2)
    flows = []
    for flow in ("shear", "extension"):
        for key, colour in colours.items():
            pts = sorted((p for p in points if p.flow == flow and in_series(p, key) and p.rate is not None),
                         key=lambda p: p.rate)
            rows = [(p.rate, a["anisotropy"], a["near"]) for p in pts
                    for a in [suspflow_claims.contact_anisotropy(p)] if a is not None and a["near"] > 0]
            if rows:
                x, aniso, near = (np.array(c) for c in zip(*rows))
                ax_a.plot(x, aniso, marker="o", color=colour, **FLOW_STYLE[flow])
                ax_n.plot(x, near, marker="o", color=colour, **FLOW_STYLE[flow])
                flows += [flow] if flow not in flows else []
    if not flows:
        plt.close(fig)
        raise Missing("no run has near contacts in contact_angles.tsv")
    for ax in (ax_a, ax_n):
        log_axis(ax, "x")
        ax.xaxis.set_minor_formatter(NullFormatter())   # half-width panels: major labels only
    log_axis(ax_n, "y")
    ax_a.set(xlabel=RATE_LABEL, ylabel=r"anisotropy $|\int g_c e^{2i\theta}| / \int g_c$", ylim=(0, 1),
             title="1: chains along one axis, 0: isotropic network")
    ax_n.set(xlabel=RATE_LABEL, ylabel=r"near contacts per particle $\int g_c\,d\theta$",
             title="Near contacts, |r| < 2.02 a")
    legend(ax_a, colours, flows, loc="lower left")
    return save(fig, out, "contact_anisotropy")


def response_vs_beta3(points, out):
    """kappa, lambda0, lambda3, angle and p against beta3 (0 extension ... 1 shear), one curve per
    (phi, size_ratio, rate) with three flow types or more."""
    groups = {}
    for p in points:
        b = sa.beta3_of(p.flow)
        if b is not None and "kappa" in p.stats:
            groups.setdefault((p.phi, p.size_ratio, p.rate), []).append((b, p))
    groups = {k: sorted(v, key=lambda bp: bp[0]) for k, v in groups.items() if len({b for b, _ in v}) >= 3}
    if not groups:
        raise Missing("no (phi, size_ratio, rate) has three flow types or more")
    panels = [("kappa", r"$\kappa/\eta_0$"), ("lambda0", r"$\lambda_0/\eta_0$"), ("lambda3", r"$\lambda_3/\eta_0$"),
              ("angle", "reorientation angle (deg)"), ("pressure", r"$p/(\eta_0\dot\varepsilon)$")]
    fig, axes = new_figure("response_vs_beta3", nrows=2, ncols=3)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (q, label) in zip(axes.flat, panels):
        for i, (key, bps) in enumerate(sorted(groups.items(), key=lambda kv: tuple((x is None, x) for x in kv[0]))):
            pts = [(b, p) for b, p in bps if q in p.stats]
            phi, ratio, rate = (("?" if x is None else f"{x:g}") for x in key)
            ax.errorbar([b for b, _ in pts], [p.mean(q) for _, p in pts], yerr=[p.error(q) for _, p in pts],
                        marker="o", capsize=3, color=colours[i % len(colours)],
                        label=rf"$\phi$ = {phi}, $a_2/a_1$ = {ratio}, rate {rate}")
        if q in ("lambda3", "angle"):
            ax.axhline(0, color="grey", linewidth=0.8)
        ax.set(xlabel=r"$\beta_3$ (0 extension, 1 shear)", ylabel=label)
    axes.flat[-1].axis("off")
    axes.flat[0].legend(fontsize="small")
    fig.suptitle("Response functions against the flow type (bars: std over seeds; one run: sem)")
    return save(fig, out, "response_vs_beta3")


def spread(values, sems):
    """Mean and error bar of one point: std over its runs, or the lone run's own sem."""
    if len(values) > 1:
        return float(np.mean(values)), float(np.std(values, ddof=1))
    return values[0], sems[0]


def flow_curve(points, out):
    """Stress-controlled runs (physics.md 8.7): kappa against the held stress, and the held stress
    against the rate the runs took, one curve per (flow, phi, size_ratio); the rate-controlled runs
    of the same suspension beside them (open squares, stress = rate kappa / 12 pi).  Where the flow
    curve is S-shaped the rate falls while the stress rises: a branch no rate-controlled run holds."""
    held, imposed = {}, {}
    for p in points:
        for r in p.runs:
            s = r.summary or {}
            kappa = r.value("kappa")
            if kappa is None or not isinstance(s.get("rate"), (int, float)):
                continue
            key = (str(p.flow).split(" stress=")[0], p.phi, p.size_ratio)
            if s.get("control") == "stress" and isinstance(s.get("stress"), (int, float)):
                rate_sem = s.get("rate_sem") if isinstance(s.get("rate_sem"), (int, float)) else math.nan
                held.setdefault(key, {}).setdefault(s["stress"], []).append((kappa[0], kappa[1], float(s["rate"]), rate_sem))
            elif s.get("control", "rate") == "rate":
                imposed.setdefault(key, {}).setdefault(float(s["rate"]), []).append(kappa)
    if not held:
        raise Missing("no stress-controlled runs")
    fig, (left, right) = new_figure("flow_curve", ncols=2)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    to_stress = 1.0 / (12.0 * math.pi)   # eps_dot kappa in F_R(0)/a^2 = rate kappa / (12 pi)
    for i, (key, by_stress) in enumerate(sorted(held.items(), key=lambda kv: tuple((x is None, x) for x in kv[0]))):
        stresses = sorted(by_stress)
        kappa = [spread([v[0] for v in by_stress[t]], [v[1] for v in by_stress[t]]) for t in stresses]
        rate = [spread([v[2] for v in by_stress[t]], [v[3] for v in by_stress[t]]) for t in stresses]
        flow, phi, ratio = (("?" if x is None else f"{x:g}" if isinstance(x, float) else x) for x in key)
        colour = colours[i % len(colours)]
        label = rf"{flow}, $\phi$ = {phi}, $a_2/a_1$ = {ratio}"
        left.errorbar(stresses, [k[0] for k in kappa], yerr=[k[1] for k in kappa], marker="o", capsize=3,
                      color=colour, label=label + ": stress held")
        right.errorbar([r[0] for r in rate], stresses, xerr=[r[1] for r in rate], marker="o", capsize=3, color=colour,
                       label=label + ": stress held")
        if key in imposed:
            rates = sorted(imposed[key])
            k = [spread([v[0] for v in imposed[key][q]], [v[1] for v in imposed[key][q]]) for q in rates]
            stress = [q * m * to_stress for q, (m, _) in zip(rates, k)]
            stress_err = [q * e * to_stress for q, (_, e) in zip(rates, k)]
            style = dict(marker="s", mfc="none", linestyle=":", capsize=3, color=colour, label=label + ": rate held")
            left.errorbar(stress, [m for m, _ in k], yerr=[e for _, e in k], xerr=stress_err, **style)
            right.errorbar(rates, stress, yerr=stress_err, **style)
    for ax in (left, right):
        log_axis(ax, "x")
        log_axis(ax, "y")
    left.set(xlabel=r"stress $\dot\varepsilon\kappa\,a^2/F_R(0)$", ylabel=r"$\kappa/\eta_0$")
    right.set(xlabel=RATE_LABEL + " (a stress-held run: its mean)", ylabel=r"stress $\dot\varepsilon\kappa\,a^2/F_R(0)$")
    left.legend(fontsize="small")
    fig.suptitle("Flow curve under stress and rate control (bars: std over seeds; one run: block sem)")
    return save(fig, out, "flow_curve")


FIGURES = [kappa_vs_rate, trouton_like_ratio, pressure_ratios_extension, angle_vs_rate,
           gr_maps, contact_angles_polar, contact_anisotropy, response_vs_beta3, flow_curve]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="folder for the PNG files")
    ap.add_argument("paths", nargs="+", metavar="RUN_DIR_OR_ROOT")
    args = ap.parse_args(argv)
    try:
        points = sa.load_points(args.paths)
        os.makedirs(args.out, exist_ok=True)
    except (sa.AnalysisError, OSError) as e:
        print(f"figures.py: {e}", file=sys.stderr)
        return 2
    status = 0
    for figure in FIGURES:
        try:
            print(f"wrote {figure(points, args.out)}")
        except Missing as e:
            print(f"skipped {figure.__name__}: {e}")
        except sa.AnalysisError as e:
            print(f"figures.py: {figure.__name__} not written: {e}", file=sys.stderr)
            status = 2
        finally:
            plt.close("all")
    return status


if __name__ == "__main__":
    sys.exit(main())
