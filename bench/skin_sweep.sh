#!/bin/sh
# skin_sweep.sh: the neighbour skin's cost in every solver regime.  The skin
# leaves the trajectory unchanged (the lists always hold every pair within r_c); it trades
# rebuilds (and, on the factor paths, a symbolic analysis plus a factorisation per rebuild)
# against the size of the pair lists.  Each case runs every skin in SKINS, one run at a time,
# PASSES times interleaved, then one table row per run: cost per unit strain and the counters.
#   CASES="n500_pcg n500_stiff n2000 n2000_ext n500_ext" SKINS="0.2 0.3 0.4" PASSES=2
#   OUT=runs/skin BUILD=build
# Cases (all phi = 0.54):
#   n500_pcg    shear, rate 0.02, contact-free start, solver pcg (the factor at every rebuild)
#   n500_stiff  shear, rate 0.05, start with 117 contacts, kn 1e6 (auto switches to the factor)
#   n500_ext    extension, rate 0.02, contact-free start, default solver
#   n2000       shear, rate 0.02, generator start (box 5:5:2), default solver
#   n2000_ext   extension, the same
set -eu
cd "$(dirname "$0")/.."
CASES="${CASES:-n500_pcg n500_stiff n500_ext n2000 n2000_ext}"; SKINS="${SKINS:-0.2 0.3 0.4}"
PASSES="${PASSES:-2}"; OUT="${OUT:-runs/skin}"; BUILD="${BUILD:-build}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
mkdir -p "$OUT"
free_start="--config tests/reference/conf_N500_phi054.txt"
contact_start="--config tests/reference/conf_N500_contacts.txt"
gen2000="--set particles.generator.n=2000 --set particles.generator.phi=0.54 --set particles.generator.aspect=[5,5,2] --set particles.generator.seed=1"

case_args() {  # case -> "app strain options"
    case "$1" in
        n500_pcg) echo "shear 0.2 $free_start --rate 0.02 --set numerics.solver=\"pcg\"" ;;
        n500_stiff) echo "shear 0.05 $contact_start --rate 0.05 --set physics.kn=1e6" ;;
        n500_ext) echo "extension 0.2 $free_start --rate 0.02" ;;
        n2000) echo "shear 0.1 $gen2000 --rate 0.02" ;;
        n2000_ext) echo "extension 0.1 $gen2000 --rate 0.02" ;;
        *) echo "skin_sweep.sh: unknown case $1" >&2; exit 2 ;;
    esac
}

pass=1
while [ "$pass" -le "$PASSES" ]; do
    for c in $CASES; do
        # shellcheck disable=SC2046
        set -- $(case_args "$c")
        app=$1; strain=$2; shift 2
        for skin in $SKINS; do
            dir="$OUT/${c}_skin${skin}_pass$pass"
            "$BUILD/apps/suspflow-$app" "$@" --strain "$strain" --threads 1 --out "$dir" --overwrite \
                --set numerics.skin="$skin" --set output.snapshot_interval=0 --set output.transient=0 \
                > "$dir.log" 2>&1 || echo "FAILED: $dir (see $dir.log)"
        done
    done
    pass=$((pass + 1))
done

/usr/bin/python3 - "$OUT" <<'PY'
import json, os, re, sys
out = sys.argv[1]
rows = []
for name in os.listdir(out):
    m = re.fullmatch(r"(.+)_skin([0-9.]+)_pass(\d+)", name)
    path = os.path.join(out, name, "summary.json")
    if not m or not os.path.exists(path):
        continue
    s = json.load(open(path))
    rows.append((m.group(1), float(m.group(2)), int(m.group(3)), s))
print("| case | skin | pass | s per unit strain | steps | rebuilds | analyses | factorisations | CG iterations | kappa/eta0 |")
print("|---|---|---|---|---|---|---|---|---|---|")
for case, skin, p, s in sorted(rows, key=lambda r: (r[0], r[1], r[2])):
    kappa = s.get("kappa", {}).get("mean")
    kappa = "n/a" if kappa is None else f"{kappa:.10g}"
    print(f"| {case} | {skin:g} | {p} | {s['wall_seconds'] / s['strain']:.1f} | {s['steps']} | "
          f"{s['neighbour_rebuilds']} | {s['analyses']} | {s['factorisations']} | {s['pcg_iterations']} | {kappa} |")
PY
