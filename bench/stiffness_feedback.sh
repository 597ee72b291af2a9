#!/bin/sh
# stiffness_feedback.sh: kn = "auto" by the feedback (physics.md 8.6) against the rate rule and
# against near-rigid contacts (kn 1e6), in the thickened state: N = 500, phi = 0.54, rate 0.05,
# both flows, from the contact-free start tests/reference/conf_N500_phi054.txt to strain 1.5,
# averages over strain 0.75-1.5, every other setting at its default.  Two runs side by side.
#
#   BUILD=build OUT=runs/stiffness_feedback bench/stiffness_feedback.sh
#   /usr/bin/python3 bench/stiffness_feedback.py runs/stiffness_feedback
set -eu
cd "$(dirname "$0")/.."
BUILD="${BUILD:-build}"; OUT="${OUT:-runs/stiffness_feedback}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
mkdir -p "$OUT"
one() {
    name=$1 flow=$2; shift 2
    [ -f "$OUT/$name/summary.json" ] && return 0
    "$BUILD/apps/suspflow-$flow" --config tests/reference/conf_N500_phi054.txt --rate 0.05 --strain 1.5 \
        --threads 1 --out "$OUT/$name" --overwrite --set output.transient=0.75 --set output.snapshot_interval=0 \
        --set output.microstructure=false "$@" > "$OUT/$name.log" 2>&1 || echo "FAILED: $OUT/$name (see $OUT/$name.log)"
}
for flow in shear extension; do
    ( one "feedback_$flow" "$flow"; one "rule_$flow" "$flow" --set physics.auto_stiffness=rate;
      one "kn1e6_$flow" "$flow" --set physics.kn=1e6 ) &
done
wait
