#!/bin/sh
# thickened_cost.sh: what the converged thickened state costs (docs/performance.md, "Cost of the
# converged thickened state").  N = 500, phi = 0.54, rate 0.05, FLOW (default shear) from the
# contact-free start tests/reference/conf_N500_phi054.txt to STRAIN (default 1.0), averages after
# TRANSIENT (default 0.5), four runs, two at a time on one core each (JOBS=1: one after another,
# beside one other job):
#   default     every setting at its default: implicit springs, dt_max 2e-4 and the spring bound
#               dt <= 4 / (kt M_t), kn by the feedback;
#   dtmax       the same without the spring bound (dt_max alone);
#   explicit    the same model with explicit springs at their stability bound (spring_dt_bound
#               "auto", no dt_max): the resolved explicit run;
#   unresolved  explicit springs at the displacement rule alone with kn 1e5, kt 5e4: the issue's
#               unresolved run (kappa decided by the step, not the model).
# SET adds --set options to every run (SET="--set numerics.solver_tolerance=1e-6").
# Nothing else should run (with JOBS=1, one other job).  The table follows (bench/thickened_cost.py).
#   BUILD=build OUT=runs/thickened_cost FLOW=shear bench/thickened_cost.sh
#   STRAIN=2 TRANSIENT=1 JOBS=1 OUT=runs/thickened_cost_2 bench/thickened_cost.sh   # the stiffer state later on
set -eu
cd "$(dirname "$0")/.."
BUILD="${BUILD:-build}"; OUT="${OUT:-runs/thickened_cost}"; FLOW="${FLOW:-shear}"
STRAIN="${STRAIN:-1.0}"; TRANSIENT="${TRANSIENT:-0.5}"; JOBS="${JOBS:-2}"; SET="${SET:-}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
mkdir -p "$OUT"
one() {
    name="${FLOW}_$1"; shift
    [ -f "$OUT/$name/summary.json" ] && return 0
    "$BUILD/apps/suspflow-$FLOW" --config tests/reference/conf_N500_phi054.txt --rate 0.05 --strain "$STRAIN" \
        --threads 1 --out "$OUT/$name" --overwrite --set output.transient="$TRANSIENT" \
        --set output.snapshot_interval=0 --set output.microstructure=false $SET "$@" > "$OUT/$name.log" 2>&1 \
        || echo "FAILED: $OUT/$name (see $OUT/$name.log)"
}
rest() {
    one default
    one dtmax --set numerics.spring_dt_bound=0
    one unresolved --set numerics.contact_integrator=explicit --set numerics.spring_dt_bound=0 \
        --set numerics.dt_max=0 --set physics.kn=1e5 --set physics.kt=5e4
}
if [ "$JOBS" = 1 ]; then
    one explicit --set numerics.contact_integrator=explicit --set numerics.dt_max=0
    rest
else
    one explicit --set numerics.contact_integrator=explicit --set numerics.dt_max=0 &
    rest &
    wait
fi
/usr/bin/python3 bench/thickened_cost.py "$OUT" "$FLOW"
