#!/bin/sh
# thickened_ab.sh: two builds side by side in a thickened state (where a study spends most of
# its time), from the same checkpoint of a run in progress.  Each pass copies the run folder
# twice, resumes it with both builds at once (one core each, as a campaign runs them) for
# SECONDS, interrupts both (SIGUSR1: finish the step, checkpoint) and prints the step and
# strain each reached.  The second pass swaps the start order.  Nothing else should run.
#   bench/thickened_ab.sh OLD_BIN NEW_BIN SCENE RUN_FOLDER [SECONDS] [PASSES]
# e.g. (a study run at phi 0.54, extension, rate 0.1, from its checkpoint at strain 5)
#   bench/thickened_ab.sh /work/campaign/bin-0.1.0/suspflow-extension build/apps/suspflow-extension \
#       /work/campaign/paper_study/scenes/phi0.54_ratio1_extension_rate0.1_seed2.toml /tmp/exp/a 60 2
set -eu
[ $# -ge 4 ] || { echo "usage: $0 OLD_BIN NEW_BIN SCENE RUN_FOLDER [SECONDS] [PASSES]" >&2; exit 2; }
old="$1"; new="$2"; scene="$3"; folder="$4"; seconds="${5:-60}"; passes="${6:-2}"
[ -f "$folder/checkpoint.bin" ] || { echo "$0: $folder/checkpoint.bin: missing (a run in progress is needed)" >&2; exit 2; }
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
start_step() { sed -n 's/^resuming from .* at strain \([0-9.e+-]*\), step \([0-9]*\)$/\1 \2/p' "$1"; }
reached() { sed -n 's/^interrupted at strain \([0-9.e+-]*\), step \([0-9]*\):.*/\1 \2/p' "$1"; }
pass=1
while [ "$pass" -le "$passes" ]; do
    if [ $((pass % 2)) -eq 1 ]; then order="old new"; else order="new old"; fi
    for who in $order; do
        rm -rf "$work/$who" && cp -r "$folder" "$work/$who" && rm -f "$work/$who/summary.json"
        if [ "$who" = old ]; then bin="$old"; else bin="$new"; fi
        timeout -s USR1 "$seconds" "$bin" "$scene" --out "$work/$who" --resume --threads 1 \
            > "$work/$who.log" 2>&1 &
    done
    wait || true
    for who in old new; do
        set -- $(start_step "$work/$who.log") $(reached "$work/$who.log")
        [ $# -eq 4 ] || { echo "$0: $who did not resume and stop as expected; its log:" >&2; cat "$work/$who.log" >&2; exit 3; }
        echo "pass $pass $who: strain $1 -> $3, steps $(( $4 - $2 )) in $seconds s"
    done
    pass=$((pass + 1))
done
