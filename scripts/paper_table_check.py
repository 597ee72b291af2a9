#!/usr/bin/python3
"""paper_table_check: the physics that scripts/paper_table.sh names, asserted within bands.

    paper_table_check.py OUT     (OUT holds <flow>_ratio<r>_rate<rate>/summary.json)

Each band is a property of the model the paper reports (Seto, Giusteri & Martiniello, section 3)
or a limit of the contact model, wide enough for one seed at N = 500 and the numerics of any
converged default, narrow enough that a broken force, stress or flow leaves it. One line per
check (ok/FAIL, what, the measured value, the band); exit 1 when a run is missing or a check fails.
"""
import json
import math
import os
import sys

RUNS = [(flow, ratio, rate) for ratio, rate in [("1.0", "0.02"), ("1.0", "0.05"), ("1.0", "0.01"), ("1.0", "0.005"),
                                                ("1.4", "0.05"), ("1.4", "0.005")] for flow in ("shear", "extension")]


def load(out):
    runs, missing = {}, []
    for flow, ratio, rate in RUNS:
        path = os.path.join(out, f"{flow}_ratio{ratio}_rate{rate}", "summary.json")
        try:
            with open(path) as f:
                runs[(flow, float(ratio), float(rate))] = json.load(f)
        except (OSError, ValueError) as e:
            missing.append(f"{path}: {e}")
    return runs, missing


def checks(runs):
    """[(ok, what, measured, band)] over the runs present."""
    out = []

    def band(what, value, lo, hi):
        out.append((lo <= value <= hi, what, f"{value:.4g}", f"[{lo:g}, {hi:g}]"))

    mean = lambda s, q: s[q]["mean"]
    sem = lambda s, q: s[q]["sem"] if isinstance(s[q]["sem"], (int, float)) else math.inf
    for (flow, ratio, rate), s in sorted(runs.items()):
        name = f"{flow} a2/a1 {ratio:g} rate {rate:g}"
        # A suspension at phi = 0.54 is far more viscous than the solvent (kappa = 2 eta0 without particles).
        band(f"{name}: kappa/eta0 well above the solvent's 2", mean(s, "kappa"), 10, 5000)
        band(f"{name}: pressure > 0 (repulsion and contacts push)", mean(s, "pressure"), 1e-9, 1e5)
        # The contact model holds only for small overlaps (physics.md 5; the paper's < 3-5 % of a).
        band(f"{name}: largest overlap of the whole run (a)", s["max_overlap_whole_run"], 0, 0.05)
        if flow == "extension":
            # Planar extension is symmetric under the reflection that maps d1, d2 onto themselves
            # with d3 reversed: the principal axes follow the flow's (physics.md 10).
            a, e = mean(s, "angle"), sem(s, "angle")
            out.append((abs(a) <= 1.0 + 3 * e, f"{name}: reorientation angle zero within 1 deg + 3 sem",
                        f"{a:.3g} ± {e:.2g}", "|angle| <= 1 + 3 sem"))
        if rate <= 0.005:
            # Below thickening the repulsion keeps the surfaces apart: almost no contacts.
            band(f"{name}: contacts per particle below thickening", mean(s, "contacts_per_particle"), 0, 0.05)
            band(f"{name}: kappa/eta0 below thickening (paper: about 40-50 at phi 0.54)", mean(s, "kappa"), 30, 70)
    for flow in ("shear", "extension"):
        for ratio in (1.0, 1.4):
            low, high = runs.get((flow, ratio, 0.005)), runs.get((flow, ratio, 0.05))
            if low and high:
                name = f"{flow} a2/a1 {ratio:g}"
                # Thickening: a contact network forms and kappa rises with the rate.
                band(f"{name}: contacts per particle at rate 0.05 (thickened)", mean(high, "contacts_per_particle"), 0.5, 6)
                band(f"{name}: kappa(0.05) / kappa(0.005) (shear thickening)", mean(high, "kappa") / mean(low, "kappa"), 1.2, 50)
    for ratio, lo, hi, why in [(1.0, 1.0, 1.5, "monodisperse: extension more viscous than shear below thickening"),
                               (1.4, 0.85, 1.25, "a2/a1 = 1.4: the flow-type dependence nearly vanishes")]:
        shear, ext = runs.get(("shear", ratio, 0.005)), runs.get(("extension", ratio, 0.005))
        if shear and ext:
            band(f"kappa ext / kappa shear at rate 0.005, {why}", mean(ext, "kappa") / mean(shear, "kappa"), lo, hi)
    return out


def main(argv):
    if len(argv) != 2:
        print("usage: paper_table_check.py OUT", file=sys.stderr)
        return 2
    runs, missing = load(argv[1])
    for m in missing:
        print(f"FAIL missing run: {m}")
    results = checks(runs)
    for ok, what, value, rule in results:
        print(f"{'ok  ' if ok else 'FAIL'} {what}: {value} (band {rule})")
    failed = len(missing) + sum(not ok for ok, *_ in results)
    print(f"{len(results)} checks on {len(runs)} runs, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
