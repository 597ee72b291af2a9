#!/bin/sh
# build.sh: install the dependencies (idempotent) and build suspflow in ./build (Release).
set -eu
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
