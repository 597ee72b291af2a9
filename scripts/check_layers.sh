#!/bin/sh
# check_layers.sh: the include direction of design.md 2, checked on every source file.
# components: std and Eigen only; engine: no systems/ or apps/; systems: never each other
# (only their own header and systems/shared/), except systems/schedule.cpp.
set -u
cd "$(dirname "$0")/.."
out=$(
  for f in components/*.hpp; do grep -H '#include' "$f" | grep -v -E '#include (<Eigen/|<(array|cstdint|cstddef|vector|string|optional)>|"components/)'; done
  for f in engine/*.hpp engine/*.cpp; do grep -H -E '#include "(systems|apps)/' "$f"; done
  for f in systems/*.hpp systems/*.cpp; do
      base=$(basename "$f"); stem=${base%.*}; [ "$stem" = schedule ] && continue
      grep -H -E '#include "systems/' "$f" | grep -v -E "\"systems/(shared/|$stem\\.hpp)"
  done
)
[ -z "$out" ] && { echo "layers: ok"; exit 0; }
echo "layer violations (design.md 2):"
echo "$out"
exit 1
