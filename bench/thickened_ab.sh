#!/bin/sh
# thickened_ab.sh: two builds side by side in a thickened state (where a study spends most of
# its time), from the same checkpoint of a run in progress.  Each pass copies the run folder
# twice, resumes it with both builds at once (one core each, as a campaign runs them) for
# SECONDS, interrupts both (SIGUSR1: finish the step, checkpoint) and prints the step and
# strain each reached.  Each build is pinned to a core (taskset) and the next pass swaps the
# cores and the start order: the two cores of a virtual machine need not run at one speed.
# OLD_ARGS and NEW_ARGS add options to one side's command (with --retune: the same build under
# other numerics, e.g. NEW_ARGS="--set numerics.stick_slip_iterations=0").  Nothing else should run.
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
start_step() { sed -n 's/^resuming from .* at strain \([0-9.e+-]*\), step \([0-9]*\).*$/\1 \2/p' "$1"; }
retune=""; [ -n "${OLD_ARGS:-}${NEW_ARGS:-}" ] && retune="--retune"
pin() { if command -v taskset > /dev/null; then echo "taskset -c $1"; fi; }
reached() { sed -n 's/^interrupted at strain \([0-9.e+-]*\), step \([0-9]*\):.*/\1 \2/p' "$1"; }
pass=1
while [ "$pass" -le "$passes" ]; do
    if [ $((pass % 2)) -eq 1 ]; then order="old new"; else order="new old"; fi
    core=0
    for who in $order; do
        rm -rf "$work/$who" && cp -r "$folder" "$work/$who" && rm -f "$work/$who/summary.json" "$work/$who/run.lock"
        if [ "$who" = old ]; then bin="$old"; args="${OLD_ARGS:-}"; else bin="$new"; args="${NEW_ARGS:-}"; fi
        # shellcheck disable=SC2086  # the pinning and the options are words
        $(pin $core) timeout -s USR1 "$seconds" "$bin" "$scene" --out "$work/$who" --resume $retune --threads 1 $args \
            > "$work/$who.log" 2>&1 &
        core=$((core + 1))
    done
    wait || true
    for who in old new; do
        set -- $(start_step "$work/$who.log") $(reached "$work/$who.log")
        [ $# -eq 4 ] || { echo "$0: $who did not resume and stop as expected; its log:" >&2; cat "$work/$who.log" >&2; exit 3; }
        echo "pass $pass $who: strain $1 -> $3, steps $(( $4 - $2 )) in $seconds s"
    done
    pass=$((pass + 1))
done
