#!/bin/sh
# kn_sweep.sh: contact-stiffness convergence above thickening.  Simple shear
# at RATE from the contact-free start tests/reference/conf_N500_phi054.txt, one run per kn
# (hydrodynamic units; the dashpot time t_c stays fixed), then one table row per run.
#   KNS="1e4 3e4 1e5 3e5" RATE=0.05 STRAIN=4 JOBS=2 OUT=runs/kn BUILD=build
set -eu
cd "$(dirname "$0")/.."
KNS="${KNS:-1e4 3e4 1e5 3e5}"; RATE="${RATE:-0.05}"; STRAIN="${STRAIN:-4}"; JOBS="${JOBS:-2}"
OUT="${OUT:-runs/kn}"; BUILD="${BUILD:-build}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
mkdir -p "$OUT"
for kn in $KNS; do echo "$kn"; done | xargs -P "$JOBS" -I{} sh -c '
    "$1"/apps/suspflow-shear --config tests/reference/conf_N500_phi054.txt --rate "$2" --strain "$3" \
        --threads 1 --out "$4/shear_kn$5" --overwrite --set physics.kn="$5" --set output.snapshot_interval=0 \
        > "$4/shear_kn$5.log" 2>&1 || echo "FAILED: $4/shear_kn$5"
' sh "$BUILD" "$RATE" "$STRAIN" "$OUT" {}
/usr/bin/python3 scripts/summarize_runs.py "$OUT"/*/summary.json
