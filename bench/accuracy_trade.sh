#!/bin/sh
# accuracy_trade.sh: the speed-accuracy trade.  Every knob setting runs from
# the same contact-free start (tests/reference/conf_N500_phi054.txt, phi = 0.54, rate RATE):
#   traj: to strain TRAJ_STRAIN; final positions against the tight reference (trajectory error)
#   bias: to strain BIAS_STRAIN; time-averaged kappa against the tight reference, with sems
# then bench/accuracy_trade.py writes the table and the Pareto plot.  Environment knobs:
#   PHASE=all|traj|bias RATE=0.02 TRAJ_STRAIN=0.2 BIAS_STRAIN=5 JOBS=2 OUT=runs/trade BUILD=build
#   ONLY="name ..." (run only these settings; the table still reads every run in OUT)
set -eu
cd "$(dirname "$0")/.."
PHASE="${PHASE:-all}"; RATE="${RATE:-0.02}"; TRAJ_STRAIN="${TRAJ_STRAIN:-0.2}"; BIAS_STRAIN="${BIAS_STRAIN:-5}"
JOBS="${JOBS:-2}"; OUT="${OUT:-runs/trade}"; BUILD="${BUILD:-build}"; ONLY="${ONLY:-}"
CONFIG="${CONFIG:-tests/reference/conf_N500_phi054.txt}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
mkdir -p "$OUT"

# name | scene overrides (the defaults: predictor-corrector, disp_max 1e-3, solver auto at 1e-6,
# lub_max_gap 0.5, skin 0.2, kn automatic).  "reference" is the tight run every other is compared with.
settings() {
cat <<'LIST'
reference|numerics.disp_max=2.5e-4 numerics.solver="pcg" numerics.solver_tolerance=1e-13 numerics.refactor_iterations=8
default|
disp_max_5e-4|numerics.disp_max=5e-4
disp_max_2e-3|numerics.disp_max=2e-3
disp_max_4e-3|numerics.disp_max=4e-3
euler_1e-3|numerics.integrator="euler"
euler_5e-4|numerics.integrator="euler" numerics.disp_max=5e-4
direct|numerics.solver="direct"
pcg_tol_1e-6|numerics.solver="pcg"
pcg_tol_1e-8|numerics.solver="pcg" numerics.solver_tolerance=1e-8
pcg_tol_1e-10|numerics.solver="pcg" numerics.solver_tolerance=1e-10
block_jacobi_tol_1e-6|numerics.solver="block-jacobi"
block_jacobi_tol_1e-10|numerics.solver="block-jacobi" numerics.solver_tolerance=1e-10
auto_tol_1e-8|numerics.solver_tolerance=1e-8
refactor_4|numerics.solver="pcg" numerics.refactor_iterations=4
refactor_16|numerics.solver="pcg" numerics.refactor_iterations=16
lub_max_gap_0.25|physics.lub_max_gap=0.25
lub_max_gap_1|physics.lub_max_gap=1.0
skin_0.4|numerics.skin=0.4
skin_0.8|numerics.skin=0.8
kn_3e4|physics.kn=3e4
kn_1e5|physics.kn=1e5
LIST
}

# The bias phase skips the knobs that leave the equations unchanged (solver path and
# tolerance, refactorisation threshold, skin): their trajectory error shows they agree to 1e-9.
# pcg_tol_1e-10 stays in it: it was the default before auto at 1e-6.
bias_worthy() {
    case "$1" in direct|pcg_tol_1e-6|pcg_tol_1e-8|block_jacobi_*|auto_*|refactor_*|skin_*) return 1 ;; *) return 0 ;; esac
}

run_phase() {  # phase strain
    jobs="$OUT/$1_jobs.txt"
    : > "$jobs"
    settings | while IFS='|' read -r name overrides; do
        if [ "$1" = bias ] && ! bias_worthy "$name"; then continue; fi
        if [ -n "$ONLY" ] && ! echo " $ONLY " | grep -q " $name "; then continue; fi
        echo "$name|$overrides" >> "$jobs"
    done
    # shellcheck disable=SC2016
    tr '\n' '\0' < "$jobs" | xargs -0 -P "$JOBS" -I{} sh -c '
        line="$1"; name=${line%%|*}; overrides=${line#*|}
        dir="$2/$3_$name"; sets=""
        for o in $overrides; do sets="$sets --set $o"; done
        # shellcheck disable=SC2086
        "$4"/apps/suspflow-shear --config "$5" --rate "$6" --strain "$7" --threads 1 --out "$dir" --overwrite \
            --set output.snapshot_interval="$7" $sets > "$dir.log" 2>&1 || echo "FAILED: $dir (see $dir.log)"
    ' sh {} "$OUT" "$1" "$BUILD" "$CONFIG" "$RATE" "$2"
}

case "$PHASE" in
    traj) run_phase traj "$TRAJ_STRAIN" ;;
    bias) run_phase bias "$BIAS_STRAIN" ;;
    all) run_phase traj "$TRAJ_STRAIN"; run_phase bias "$BIAS_STRAIN" ;;
    *) echo "accuracy_trade.sh: PHASE=$PHASE; expected all, traj or bias" >&2; exit 2 ;;
esac
/usr/bin/python3 bench/accuracy_trade.py "$OUT"
