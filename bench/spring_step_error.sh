#!/bin/sh
# spring_step_error.sh: where the step error of implicit springs comes from (docs/performance.md,
# "Converged frictional thickening").  The start and settings of bench/contact_convergence.sh
# (N = 500, phi = 0.54, tests/reference/conf_N500_phi054.txt, kt = kn / 2, implicit springs,
# fixed steps) at a COARSE and a FINE step, to strain 0.45, for three friction laws: mu = 1 (the
# model), mu = 0 (no tangential spring) and mu = 100 (contacts never slide).  Prints the largest
# relative deviation of kappa(strain) of the coarse step from the fine one up to strain 0.4,
# where runs from the one start still follow each other.
#   FLOW=extension RATE=0.1 KN=1e5 COARSE=4e-4 FINE=5e-5 OUT=runs/spring_step_error BUILD=build bench/spring_step_error.sh
set -eu
cd "$(dirname "$0")/.."
FLOW="${FLOW:-extension}"; RATE="${RATE:-0.1}"; KN="${KN:-1e5}"; COARSE="${COARSE:-4e-4}"; FINE="${FINE:-5e-5}"
OUT="${OUT:-runs/spring_step_error}"; BUILD="${BUILD:-build}"; JOBS="${JOBS:-2}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1 OUT BUILD FLOW RATE KN
mkdir -p "$OUT"
for mu in 1 0 100; do for dt in "$COARSE" "$FINE"; do echo "$mu $dt"; done; done | xargs -P "$JOBS" -L 1 sh -c '
    mu=$1 dt=$2
    dir="$OUT/${FLOW}_r${RATE}_kn${KN}_mu${mu}_dt${dt}"
    [ -f "$dir/summary.json" ] && exit 0
    kt=$(awk "BEGIN { print $KN / 2 }")
    "$BUILD/apps/suspflow-$FLOW" --config tests/reference/conf_N500_phi054.txt --rate "$RATE" --strain 0.45 \
        --threads 1 --out "$dir" --overwrite --set physics.kn="$KN" --set physics.kt="$kt" \
        --set physics.mu_static="$mu" --set physics.mu_dynamic="$mu" --set numerics.contact_integrator=implicit \
        --set numerics.fixed_dt="$dt" --set output.transient=0.4 --set output.snapshot_interval=0 \
        --set output.microstructure=false > "$dir.log" 2>&1 || echo "FAILED: $dir (see $dir.log)"
' sh
/usr/bin/python3 - "$OUT" "$FLOW" "$RATE" "$KN" "$COARSE" "$FINE" <<'EOF'
import os
import sys

sys.path.insert(0, os.path.join(os.getcwd(), "scripts"))
import package_path  # noqa: E402,F401
from suspflow.analysis import read_timeseries  # noqa: E402

out, flow, rate, kn, coarse, fine = sys.argv[1:]


def series(folder):
    """(kappa, Z, sliding fraction) by strain, rounded to 1e-6."""
    t = read_timeseries(os.path.join(folder, "timeseries.tsv"))
    return {round(g, 6): (k, z, s) for g, k, z, s in
            zip(t["strain"], t["kappa"], t["contacts_per_particle"], t["sliding_fraction"])}


print("| flow | rate | kn | mu | kt*M_t*dt, coarse | kappa(0.4) coarse | fine | Z(0.4) coarse | fine | sliding(0.4) | dev. to 0.4 |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for mu in ("1", "0", "100"):
    a, b = (series(os.path.join(out, f"{flow}_r{rate}_kn{kn}_mu{mu}_dt{dt}")) for dt in (coarse, fine))
    common = [g for g in a if g in b and 0 < g <= 0.4 + 1e-9 and b[g][0]]
    dev = max(abs(a[g][0] - b[g][0]) / abs(b[g][0]) for g in common)
    end = max(common)
    spring = float(kn) / 2 * 0.70 * float(coarse) if mu != "0" else 0.0
    print(f"| {flow} | {rate} | {kn} | {mu} | {spring:.2g} | {a[end][0]:.1f} | {b[end][0]:.1f} | {a[end][1]:.2f} | "
          f"{b[end][1]:.2f} | {a[end][2]:.3f} | {100 * dev:.1f} % |")
EOF
