#!/bin/sh
# quickstart.sh: the README's main job. Installs, builds, then runs a short simple shear and a
# short planar extension of the embedded default scene (N = 200, phi = 0.54, rate 0.02) and
# prints kappa/eta0 for both. Run folders: runs/default-shear, runs/default-extension.
set -eu
cd "$(dirname "$0")/.."
./scripts/build.sh
strain="${1:-0.5}"
export OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1
./build/apps/suspflow-shear --strain "$strain" --out runs/default-shear --overwrite
./build/apps/suspflow-extension --strain "$strain" --out runs/default-extension --overwrite
