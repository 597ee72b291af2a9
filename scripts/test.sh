#!/bin/sh
# test.sh: install, build and run the default test suite (everything not labelled long/slurm).
set -eu
cd "$(dirname "$0")/.."
./scripts/build.sh
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
cd build
ctest --output-on-failure -j2 -LE "long|slurm" "$@"
