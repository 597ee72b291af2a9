#!/bin/sh
# stick_slip_error.sh: the step error of the implicit springs with and without the stick-slip
# iteration (docs/performance.md, "Stick and slip within the step").  From the contact-free start
# tests/reference/conf_N500_phi054.txt (N = 500, phi = 0.54), kt = kn / 2, fixed steps, to strain
# 0.45; each plan line is "FLOW RATE KN DT ITERATIONS", the group's reference at kt M_t dt near 1
# without the iteration.  Runs two at a time, one thread each; finished runs are kept.
#   PLAN=bench/stick_slip_error.plan OUT=runs/stick_slip_error BUILD=build JOBS=2 bench/stick_slip_error.sh
#   /usr/bin/python3 bench/stick_slip_error.py runs/stick_slip_error
set -eu
cd "$(dirname "$0")/.."
PLAN="${PLAN:-bench/stick_slip_error.plan}"; OUT="${OUT:-runs/stick_slip_error}"; BUILD="${BUILD:-build}"; JOBS="${JOBS:-2}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1 OUT BUILD
mkdir -p "$OUT"
grep -v '^#' "$PLAN" | grep . | xargs -P "$JOBS" -L 1 sh -c '
    flow=$1 rate=$2 kn=$3 dt=$4 it=$5
    dir="$OUT/${flow}_r${rate}_kn${kn}_dt${dt}_it${it}"
    [ -f "$dir/summary.json" ] && exit 0
    kt=$(awk "BEGIN { print $kn / 2 }")
    "$BUILD/apps/suspflow-$flow" --config tests/reference/conf_N500_phi054.txt --rate "$rate" --strain 0.45 \
        --threads 1 --out "$dir" --overwrite --set physics.kn="$kn" --set physics.kt="$kt" \
        --set numerics.contact_integrator=implicit --set numerics.fixed_dt="$dt" \
        --set numerics.stick_slip_iterations="$it" --set output.transient=0.4 --set output.snapshot_interval=0 \
        --set output.microstructure=false > "$dir.log" 2>&1 || echo "FAILED: $dir (see $dir.log)"
' sh
