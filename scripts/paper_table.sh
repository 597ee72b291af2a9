#!/bin/sh
# paper_table.sh: the runs of the paper's physics, measured, their table, and the physics
# asserted within bands (scripts/paper_table_check.py).
# Monodisperse phi = 0.54, mu = 1, rates 0.005 0.01 0.02 0.05, both flows; bidisperse a2/a1 = 1.4
# at 0.005 and 0.05 (shear and extension). Environment knobs (defaults = the issue's protocol):
#   N=500 STRAIN=10 JOBS=2 OUT=runs/paper EXTRA="--set numerics.disp_max=2e-3" BUILD=build
set -eu
cd "$(dirname "$0")/.."
N="${N:-500}"; STRAIN="${STRAIN:-10}"; JOBS="${JOBS:-2}"; OUT="${OUT:-runs/paper}"; EXTRA="${EXTRA:-}"
BUILD="${BUILD:-build}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
mkdir -p "$OUT"
jobs_file="$OUT/jobs.txt"
: > "$jobs_file"
# Both flows of a rate side by side, so a partial campaign still compares the flows.
for job in "1.0 0.02" "1.0 0.05" "1.0 0.01" "1.0 0.005" "1.4 0.05" "1.4 0.005"; do
    for flow in shear extension; do
        echo "$flow $job" >> "$jobs_file"
    done
done
# Each run: one thread (runs are independent; JOBS of them side by side).
xargs -P "$JOBS" -L 1 sh -c '
    flow=$0; ratio=$1; rate=$2
    dir="'"$OUT"'/${flow}_ratio${ratio}_rate${rate}"
    "'"$BUILD"'"/apps/suspflow-$flow --rate "$rate" --strain "'"$STRAIN"'" --threads 1 --out "$dir" --overwrite \
        --set particles.generator.n='"$N"' --set particles.generator.phi=0.54 \
        --set particles.generator.size_ratio="$ratio" --set particles.generator.aspect=[5,5,2] \
        --set output.snapshot_interval=0 '"$EXTRA"' > "$dir.log" 2>&1 || echo "FAILED: $dir (see $dir.log)"
' < "$jobs_file"
missing=0
while read -r flow ratio rate; do
    [ -f "$OUT/${flow}_ratio${ratio}_rate${rate}/summary.json" ] || { echo "missing: $OUT/${flow}_ratio${ratio}_rate${rate}" >&2; missing=1; }
done < "$jobs_file"
/usr/bin/python3 scripts/summarize_runs.py "$OUT"/*/summary.json
# The physics the table names, within stated bands (a missing run fails there too).
/usr/bin/python3 scripts/paper_table_check.py "$OUT" || exit 1
exit "$missing"
