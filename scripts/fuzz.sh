#!/usr/bin/env bash
# fuzz.sh: builds the libFuzzer targets (clang-14, ASan + UBSan) in build-fuzz/ and runs each
# on a corpus seeded from scenes/, tests/data/bad_inputs/ and tests/reference/ (plus truncated
# copies).  A crash, sanitizer report, leak or hang stops it with the reproducer in
# build-fuzz/artifacts/.  Usage: scripts/fuzz.sh [SECONDS | -runs=N]  (default -runs=100000)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${FUZZ_BUILD:-$root/build-fuzz}
limit=${1:--runs=100000}
case $limit in
    -runs=[0-9]*) ;;
    *[!0-9]* | '') echo "usage: $0 [SECONDS | -runs=N]" >&2; exit 2 ;;
    *) limit=-max_total_time=$limit ;;
esac

CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug \
    -DSUSPFLOW_FUZZ=ON -DSUSPFLOW_BUILD_TESTS=OFF -DSUSPFLOW_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" --target fuzz_scene fuzz_configuration -j "${JOBS:-2}"

# Seeds, laid afresh each time; the corpus each fuzzer grows stays in build-fuzz/corpus/.
seeds=$build/seeds
rm -rf "$seeds"
mkdir -p "$seeds/scene" "$seeds/configuration" "$build/artifacts"
bad=$root/tests/data/bad_inputs
cp "$root"/scenes/*.toml "$bad"/*.toml "$seeds/scene/"
cp "$bad"/*.txt "$seeds/configuration/"
for f in "$root"/scenes/*.toml; do
    head -c 300 "$f" >"$seeds/scene/head300_$(basename "$f")"
done
for f in "$root"/tests/reference/*.txt; do
    head -n 30 "$f" >"$seeds/configuration/head30_$(basename "$f")"   # box + 25 particles, valid
    head -c 2000 "$f" >"$seeds/configuration/cut_$(basename "$f")"   # ends mid-line
done

for target in scene configuration; do
    mkdir -p "$build/corpus/$target"
    echo "== fuzz_$target $limit"
    start=$(date +%s)
    "$build/tests/fuzz/fuzz_$target" "$limit" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
        -dict="$root/tests/fuzz/$target.dict" -print_final_stats=1 \
        -artifact_prefix="$build/artifacts/${target}-" \
        "$build/corpus/$target" "$seeds/$target" 2>"$build/fuzz_$target.log" || {
        tail -n 60 "$build/fuzz_$target.log" >&2
        echo "fuzz_$target FAILED; reproducer in $build/artifacts/" >&2
        exit 1
    }
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/fuzz_$target.log")
    echo "fuzz_$target: $runs executions, $(($(date +%s) - start)) s, no crash (log: $build/fuzz_$target.log)"
done
