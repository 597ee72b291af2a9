#!/bin/sh
# solver_tolerance.sh: the iterative solver's tolerance against the trajectory (docs/performance.md,
# "The solver tolerance above thickening").  The start of bench/contact_convergence.sh (N = 500,
# phi = 0.54, tests/reference/conf_N500_phi054.txt, contact-free) run to strain 0.45 with every
# numerical setting at its default except numerics.solver_tolerance, for each flow and rate.
# Prints, against the tightest tolerance, the largest relative deviation of kappa(strain) up to
# strain 0.4 (runs from one start follow each other there), the steps, the conjugate-gradient
# iterations per solve and the wall seconds of each run.
#   FLOWS="extension shear" RATES="0.1 0.0209" TOLS="1e-8 1e-6 1e-5 1e-4 1e-3" OUT=runs/solver_tolerance bench/solver_tolerance.sh
set -eu
cd "$(dirname "$0")/.."
FLOWS="${FLOWS:-extension shear}"; RATES="${RATES:-0.1 0.0209}"; TOLS="${TOLS:-1e-8 1e-6 1e-5 1e-4 1e-3}"
OUT="${OUT:-runs/solver_tolerance}"; BUILD="${BUILD:-build}"; JOBS="${JOBS:-2}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1 OUT BUILD
mkdir -p "$OUT"
for flow in $FLOWS; do for rate in $RATES; do for tol in $TOLS; do echo "$flow $rate $tol"; done; done; done |
    xargs -P "$JOBS" -L 1 sh -c '
    flow=$1 rate=$2 tol=$3
    dir="$OUT/${flow}_r${rate}_tol${tol}"
    [ -f "$dir/summary.json" ] && exit 0
    "$BUILD/apps/suspflow-$flow" --config tests/reference/conf_N500_phi054.txt --rate "$rate" --strain 0.45 \
        --threads 1 --out "$dir" --overwrite --set numerics.solver_tolerance="$tol" --set output.transient=0.4 \
        --set output.snapshot_interval=0 --set output.microstructure=false > "$dir.log" 2>&1 || echo "FAILED: $dir (see $dir.log)"
' sh
/usr/bin/python3 - "$OUT" "$FLOWS" "$RATES" "$TOLS" <<'PY'
import json
import os
import sys

sys.path.insert(0, os.path.join(os.getcwd(), "scripts"))
import package_path  # noqa: E402,F401
from suspflow.analysis import read_timeseries  # noqa: E402

out, flows, rates, tols = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split()


def series(folder):
    t = read_timeseries(os.path.join(folder, "timeseries.tsv"))
    return {round(g, 6): k for g, k in zip(t["strain"], t["kappa"])}


print("| flow | rate | tolerance | kappa(0.4) | dev. to 0.4 | steps | iterations per solve | wall s |")
print("|---|---|---|---|---|---|---|---|")
for flow in flows:
    for rate in rates:
        folders = [os.path.join(out, f"{flow}_r{rate}_tol{tol}") for tol in tols]
        ref = series(folders[0])
        for tol, folder in zip(tols, folders):
            a = series(folder)
            common = [g for g in a if g in ref and 0 < g <= 0.4 + 1e-9 and ref[g]]
            dev = max(abs(a[g] - ref[g]) / abs(ref[g]) for g in common)
            s = json.load(open(os.path.join(folder, "summary.json")))
            per = s["pcg_iterations"] / max(s["pcg_solves"], 1)
            print(f"| {flow} | {rate} | {tol} | {a[max(common)]:.1f} | {100 * dev:.2f} % | {s['steps']} | {per:.1f} | "
                  f"{s['wall_seconds']:.1f} |")
PY
