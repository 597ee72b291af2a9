#!/bin/sh
# check_layers.sh: the include direction of design.md 2, checked on every source file.
#   components          std and Eigen only
#   engine/model        components
#   engine/runtime      components, model
#   systems             components, model, runtime; never each other (only their own header
#                       and systems/shared/), except systems/schedule, which knows them all
#   engine/io           components, model
#   engine/packing      components, model, io
#   engine/simulation   all of the above
# Nothing below apps/ includes apps/, python/, tests/ or bench/.  The build's target links
# (engine/CMakeLists.txt) enforce the same order at link time.
set -u
cd "$(dirname "$0")/.."
upward() {   # upward FOLDER ALLOWED...: includes of FOLDER's files outside ALLOWED
    dir=$1; shift
    allowed=$(printf '%s|' "$@" "$dir"); allowed=${allowed%|}
    for f in "$dir"/*.hpp "$dir"/*.cpp; do
        [ -e "$f" ] || continue
        grep -H -E '#include "' "$f" | grep -v -E "#include \"($allowed)/"
    done
}
out=$(
  for f in components/*.hpp; do grep -H '#include' "$f" | grep -v -E '#include (<Eigen/|<(array|cstdint|cstddef|vector|string|optional)>|"components/)'; done
  upward engine/model components
  upward engine/runtime components engine/model
  upward engine/io components engine/model
  upward engine/packing components engine/model engine/io
  upward engine/simulation components engine/model engine/runtime systems engine/io engine/packing
  for f in systems/*.hpp systems/*.cpp systems/shared/*.hpp systems/shared/*.cpp; do
      base=$(basename "$f"); stem=${base%.*}
      if [ "$stem" = schedule ]; then
          grep -H -E '#include "' "$f" | grep -v -E '#include "(components|engine/model|engine/runtime|systems)/'
          continue
      fi
      grep -H -E '#include "' "$f" | grep -v -E "#include \"(components|engine/model|engine/runtime)/|\"systems/(shared/|$stem\\.hpp)"
  done
)
[ -z "$out" ] && { echo "layers: ok"; exit 0; }
echo "layer violations (design.md 2):"
echo "$out"
exit 1
