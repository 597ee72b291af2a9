#!/bin/sh
# targets_end_to_end.sh: the speed targets measured end to end: strain per wall-hour of whole app
# runs (one thread, one at a time) at rate RATE for N = 500 and 2000 in both flows, with the
# default settings and with the fast one (disp_max 2e-3), from the generator's random start
# (phi = 0.54, box 5:5:2, seed 1).  Prints one table row per run from its summary.json.
#   RATE=0.01 STRAIN=0.5 NS="500 2000" OUT=runs/targets BUILD=build
set -eu
cd "$(dirname "$0")/.."
RATE="${RATE:-0.01}"; STRAIN="${STRAIN:-0.5}"; NS="${NS:-500 2000}"; OUT="${OUT:-runs/targets}"; BUILD="${BUILD:-build}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
mkdir -p "$OUT"
for n in $NS; do
    for flow in shear extension; do
        for setting in default fast; do
            extra=""
            [ "$setting" = fast ] && extra="--set numerics.disp_max=2e-3"
            dir="$OUT/${flow}_n${n}_${setting}"
            # shellcheck disable=SC2086
            "$BUILD/apps/suspflow-$flow" --rate "$RATE" --strain "$STRAIN" --threads 1 --out "$dir" --overwrite \
                --set particles.generator.n="$n" --set particles.generator.phi=0.54 \
                --set "particles.generator.aspect=[5, 5, 2]" --set particles.generator.seed=1 \
                --set output.snapshot_interval=0 --set output.transient=0 $extra > "$dir.log" 2>&1
        done
    done
done
/usr/bin/python3 - "$OUT" <<'PY'
import json, os, sys
out = sys.argv[1]
print("| N | flow | setting | steps per unit strain | ms per step | strain per wall-hour |")
print("|---|---|---|---|---|---|")
for name in sorted(os.listdir(out), key=lambda s: (int(s.split("_n")[1].split("_")[0]), s)):
    path = os.path.join(out, name, "summary.json")
    if not os.path.exists(path):
        continue
    s = json.load(open(path))
    flow, rest = name.split("_n")
    n, setting = rest.split("_")
    print(f"| {n} | {flow} | {setting} | {s['steps'] / s['strain']:.0f} | "
          f"{1e3 * s['wall_seconds'] / s['steps']:.1f} | {3600 * s['strain'] / s['wall_seconds']:.0f} |")
PY
