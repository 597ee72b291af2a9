#!/usr/bin/python3
"""contact_convergence.py: the table and figure of bench/contact_convergence.sh.

Reads the run folders <flow>_r<rate>_kn<kn>_<integrator>_dt<dt> under ROOT, prints one markdown
row per run (kappa, p, Z, sliding fraction, largest overlap, steps per strain, strain per hour)
grouped by (flow, rate, kn), with the relative deviation of kappa(strain) from the finest fixed step
of its group (largest up to the averaging window, mean inside it), marks the first step from which
two successive halvings stay within one combined standard error, and writes contact_convergence.png (kappa against dt per kn) and
contact_convergence.md into --out.  Each run's step is also given as kt·M_t·dt, the sticking spring's
relaxation per step (kt = kn / 2, M_t = 0.70: physics.md 8.5; the mean step where dt is not fixed),
and a second table gives the early deviation against it; runs with the Euler step (integrator
"implicit-euler") are set beside the predictor-corrector run at the same step in a third.
"""
import argparse
import json
import math
import os
import re
import sys

M_T = 0.70   # the largest relative tangential mobility of a contact (physics.md 8.5)
NAME = re.compile(r"^(shear|extension)_r([0-9.e+-]+)_kn([0-9.e+-]+)_(implicit|implicit-euler|explicit)_dt([0-9.e+-]+|auto|bound|disp)$")


def series(folder):
    """kappa by strain (rounded to 1e-6) of a run's timeseries.tsv."""
    out, header = {}, None
    with open(os.path.join(folder, "timeseries.tsv")) as f:
        for line in f:
            if line.startswith("#"):
                continue
            cells = line.rstrip("\n").split("\t")
            if header is None:
                header = cells
                continue
            row = dict(zip(header, cells))
            out[round(float(row["strain"]), 6)] = float(row["kappa"])
    return out


def deviations(run, ref):
    """Largest relative deviation of kappa(strain) from the reference run up to the window's start
    (where trajectories from one start still follow each other), and the mean over the window."""
    a, b = run["series"], ref["series"]
    start = run["window"][0]
    early = [abs(a[g] - b[g]) / abs(b[g]) for g in a if g in b and 0 < g <= start + 1e-9 and b[g]]
    late = [abs(a[g] - b[g]) / abs(b[g]) for g in a if g in b and g > start + 1e-9 and b[g]]
    return (max(early) if early else float("nan"), sum(late) / len(late) if late else float("nan"))


def load(root):
    runs = []
    for entry in sorted(os.listdir(root)):
        m = NAME.match(entry)
        path = os.path.join(root, entry, "summary.json")
        if not m or not os.path.isfile(path):
            continue
        with open(path) as f:
            s = json.load(f)
        flow, rate, kn, integ, dt = m.groups()
        window = s["averaging_window"]
        runs.append({
            "flow": flow, "rate": float(rate), "kn": float(kn), "integrator": integ, "dt": dt,
            "dt_value": float(dt) if dt not in ("auto", "bound", "disp") else None,
            "kappa": s["kappa"]["mean"], "kappa_sem": s["kappa"]["sem"],
            "p": s["pressure"]["mean"], "Z": s["contacts_per_particle"]["mean"],
            "sliding": s["sliding_fraction"]["mean"], "overlap": s["max_overlap_whole_run"],
            "steps_per_strain": s["steps"] / s["strain"],
            "spring_steps": float(kn) / 2 * M_T * (float(dt) if dt not in ("auto", "bound", "disp")
                                                   else s["strain"] / s["steps"]),
            "strain_per_hour": 3600.0 * s["strain"] / s["wall_seconds"],
            "window": window, "series": series(os.path.join(root, entry)),
        })
    return runs


def converged_from(fixed):
    """The largest dt from which every later pair of successive halvings agrees within one combined sem."""
    fixed = sorted(fixed, key=lambda r: -r["dt_value"])
    ok = [math.fabs(a["kappa"] - b["kappa"]) <= math.hypot(a["kappa_sem"], b["kappa_sem"])
          for a, b in zip(fixed, fixed[1:])]
    for k in range(len(ok) - 1):
        if all(ok[k:]):
            return fixed[k]["dt_value"]
    return None


def table(runs):
    lines = ["| flow | rate | kn | springs | dt | kt·M_t·dt | kappa/eta0 | p | Z | sliding | max overlap | steps/strain | "
             "strain/hour | dev. to window | dev. in window |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    verdicts, errors, euler = [], [], []
    groups = sorted({(r["flow"], r["rate"], r["kn"]) for r in runs})
    for g in groups:
        members = [r for r in runs if (r["flow"], r["rate"], r["kn"]) == g]
        members.sort(key=lambda r: (r["integrator"] != "implicit", r["dt_value"] is not None, -(r["dt_value"] or 0)))
        fixed_all = [r for r in members if r["integrator"] == "implicit" and r["dt_value"] is not None]
        ref = min(fixed_all, key=lambda r: r["dt_value"]) if fixed_all else None
        for r in members:
            early, late = deviations(r, ref) if ref is not None and r is not ref else (float("nan"), float("nan"))
            if r["integrator"] == "implicit" and r["dt_value"] is not None and r is not ref:
                errors.append((r["spring_steps"], early, late, ref["spring_steps"]))
            if r["integrator"] == "implicit-euler" and r["dt_value"] is not None and ref is not None:
                twin = [t for t in fixed_all if t["dt_value"] == r["dt_value"]]
                twin_early = deviations(twin[0], ref)[0] if twin and twin[0] is not ref else float("nan")
                euler.append((r, twin[0] if twin else None, early, twin_early))
            lines.append(f"| {r['flow']} | {r['rate']:g} | {r['kn']:.0e} | {r['integrator']} | {r['dt']} | "
                         f"{r['spring_steps']:.2g} | "
                         f"{r['kappa']:.1f} ± {r['kappa_sem']:.1f} | {r['p']:.1f} | {r['Z']:.2f} | {r['sliding']:.3f} | "
                         f"{r['overlap']:.4f} | {r['steps_per_strain']:.0f} | {r['strain_per_hour']:.0f} | "
                         f"{100 * early:.1f} % | {100 * late:.1f} % |")
        fixed = [r for r in members if r["integrator"] == "implicit" and r["dt_value"] is not None]
        if len(fixed) >= 3:
            dt = converged_from(fixed)
            finest = min(fixed, key=lambda r: r["dt_value"])
            verdicts.append(f"- {g[0]} rate {g[1]:g} kn {g[2]:.0e}: implicit converged from dt = "
                            f"{dt:g}" if dt else f"- {g[0]} rate {g[1]:g} kn {g[2]:.0e}: implicit not converged")
            verdicts[-1] += f" (finest dt {finest['dt_value']:g}: kappa {finest['kappa']:.1f} ± {finest['kappa_sem']:.1f})"
    return "\n".join(lines), "\n".join(verdicts), step_error_table(errors) + "\n\n" + euler_table(euler)


def euler_table(pairs):
    """The Euler step against the predictor-corrector at the same fixed step: kappa, the early
    deviation from the group's finest predictor-corrector step."""
    if not pairs:
        return ""
    lines = ["| flow | rate | kn | dt | kt·M_t·dt | kappa, predictor-corrector | kappa, Euler | "
             "dev. to window, p-c | dev. to window, Euler |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r, twin, early, twin_early in pairs:
        pc = f"{twin['kappa']:.1f} ± {twin['kappa_sem']:.1f}" if twin else "n/a"
        lines.append(f"| {r['flow']} | {r['rate']:g} | {r['kn']:.0e} | {r['dt']} | {r['spring_steps']:.2g} | {pc} | "
                     f"{r['kappa']:.1f} ± {r['kappa_sem']:.1f} | {100 * twin_early:.1f} % | {100 * early:.1f} % |")
    return "\n".join(lines)


def step_error_table(errors, resolved_reference=3.0):
    """The largest and median deviation of kappa(strain) from the group's finest step, up to the
    window (where one start's trajectories still follow each other) and in it, for the fixed
    implicit steps in ranges of kt·M_t·dt; only groups whose finest step resolves the spring
    (kt·M_t·dt <= resolved_reference) count."""
    edges = [0, 1, 2.5, 4.5, 6, 8, 12, 25, math.inf]
    lines = ["| kt·M_t·dt | runs | dev. to window: largest | median | dev. in window: largest | median |",
             "|---|---|---|---|---|---|"]
    usable = [e for e in errors if e[3] <= resolved_reference and not math.isnan(e[1])]
    for lo, hi in zip(edges, edges[1:]):
        inside = [e for e in usable if lo < e[0] <= hi]
        if not inside:
            continue
        early = sorted(e[1] for e in inside)
        late = sorted(e[2] for e in inside)
        label = f"{lo:g}–{hi:g}" if hi != math.inf else f"> {lo:g}"
        lines.append(f"| {label} | {len(inside)} | {100 * early[-1]:.1f} % | {100 * early[len(early) // 2]:.1f} % | "
                     f"{100 * late[-1]:.1f} % | {100 * late[len(late) // 2]:.1f} % |")
    return "\n".join(lines)


def figure(runs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    groups = sorted({(r["flow"], r["rate"]) for r in runs})
    fig, axes = plt.subplots(1, len(groups), figsize=(5 * len(groups), 4), squeeze=False)
    for ax, (flow, rate) in zip(axes[0], groups):
        for kn in sorted({r["kn"] for r in runs if (r["flow"], r["rate"]) == (flow, rate)}):
            pts = sorted((r["dt_value"], r["kappa"], r["kappa_sem"]) for r in runs
                         if (r["flow"], r["rate"], r["kn"], r["integrator"]) == (flow, rate, kn, "implicit")
                         and r["dt_value"] is not None)
            if pts:
                line = ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                                   marker="o", capsize=2, label=f"implicit kn {kn:.0e}")
                for r in runs:
                    if (r["flow"], r["rate"], r["kn"], r["integrator"]) == (flow, rate, kn, "explicit"):
                        ax.axhline(r["kappa"], color=line[0].get_color(), ls="--" if r["dt"] == "bound" else ":", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("dt (strain)")
        ax.set_ylabel("kappa / eta0")
        ax.set_title(f"{flow}, rate {rate:g}\n(dashed: explicit at its bound, dotted: explicit unbounded)", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root")
    ap.add_argument("--out", default=None, help="folder for contact_convergence.md and .png")
    a = ap.parse_args()
    runs = load(a.root)
    if not runs:
        sys.exit(f"contact_convergence.py: no finished runs under {a.root}")
    text, verdicts, errors = table(runs)
    print(text)
    print()
    print(verdicts)
    print()
    print(errors)
    if a.out:
        with open(os.path.join(a.out, "contact_convergence.md"), "w") as f:
            f.write(text + "\n\n" + verdicts + "\n\n" + errors + "\n")
        figure(runs, os.path.join(a.out, "contact_convergence.png"))


if __name__ == "__main__":
    main()
