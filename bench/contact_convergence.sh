#!/bin/sh
# contact_convergence.sh: the time-step and stiffness convergence of the thickened state
# (docs/performance.md, "Converged frictional thickening").  N = 500, phi = 0.54, from the
# contact-free start tests/reference/conf_N500_phi054.txt to strain STRAIN, averaged after
# TRANSIENT; kt = kn / 2, t_c = 1e-3.  Each line of the plan is "flow rate kn integrator dt":
# implicit springs at fixed steps, at the adaptive default ("auto") or at the displacement rule
# alone ("disp": no dt_max, no spring bound); explicit springs at their stability bound ("bound",
# no dt_max) or at the displacement rule alone ("disp"); integrator "implicit-euler": implicit
# springs with the one-solve Euler step (physics.md 8.4).  Runs that finished are skipped; the table and
# figure follow (bench/contact_convergence.py).
#   PLAN=bench/contact_convergence.plan JOBS=2 OUT=runs/convergence BUILD=build bench/contact_convergence.sh
set -eu
cd "$(dirname "$0")/.."
PLAN="${PLAN:-bench/contact_convergence.plan}"; JOBS="${JOBS:-2}"; OUT="${OUT:-runs/convergence}"
BUILD="${BUILD:-build}"; STRAIN="${STRAIN:-0.75}"; TRANSIENT="${TRANSIENT:-0.4}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1 OUT BUILD STRAIN TRANSIENT
mkdir -p "$OUT"
grep -v '^#' "$PLAN" | grep . | xargs -P "$JOBS" -L 1 sh -c '
    flow=$1 rate=$2 kn=$3 integ=$4 dt=$5
    name="${flow}_r${rate}_kn${kn}_${integ}_dt${dt}"
    dir="$OUT/$name"
    [ -f "$dir/summary.json" ] && exit 0
    step=""
    case "$dt" in
        auto) ;;
        bound) step="--set numerics.dt_max=0" ;;
        disp) step="--set numerics.spring_dt_bound=0 --set numerics.dt_max=0" ;;
        *) step="--set numerics.fixed_dt=$dt" ;;
    esac
    case "$integ" in   # "implicit-euler": implicit springs with the one-solve Euler step
        *-euler) springs="${integ%-euler}"; step="$step --set numerics.integrator=euler" ;;
        *) springs="$integ" ;;
    esac
    kt=$(awk "BEGIN { print $kn / 2 }")
    "$BUILD/apps/suspflow-$flow" --config tests/reference/conf_N500_phi054.txt --rate "$rate" \
        --strain "$STRAIN" --threads 1 --out "$dir" --overwrite --set physics.kn="$kn" --set physics.kt="$kt" \
        --set numerics.contact_integrator="$springs" $step --set output.transient="$TRANSIENT" \
        --set output.snapshot_interval=0 --set output.microstructure=false > "$dir.log" 2>&1 \
        || echo "FAILED: $dir (see $dir.log)"
' sh
/usr/bin/python3 bench/contact_convergence.py --out "$OUT" "$OUT"
