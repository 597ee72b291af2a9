#!/bin/sh
# starter_scenes_test.sh BUILD_DIR SCENES_DIR: every scene file shipped in scenes/, copied to a
# fresh folder, passes --check as it is and after the edits a newcomer makes first (N = 150,
# phi 0.5, size ratio 1.4, strain 0.3); each with the app of its own flow.
set -u
build=$1 scenes=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failed=0
for f in "$scenes"/*.toml; do
    name=$(basename "$f")
    cp "$f" "$tmp/$name"
    flow=$(sed -n 's/^flow *= *"\([a-z]*\)".*/\1/p' "$f" | head -n 1)
    [ -n "$flow" ] || flow=shear
    app="$build/apps/suspflow-$flow"
    for edit in "" "--set particles.generator.n=150 --set particles.generator.phi=0.5 --set particles.generator.size_ratio=1.4 --strain 0.3"; do
        # shellcheck disable=SC2086
        out=$("$app" "$tmp/$name" --check --out "$tmp/run_$name" $edit 2>&1)
        rc=$?
        if [ "$rc" -ne 0 ]; then
            echo "FAIL $name ${edit:-as it is}: exit $rc: $out"
            failed=1
        else
            echo "ok   $name ${edit:-as it is}: $(echo "$out" | tr '\n' ' ')"
        fi
    done
done
exit $failed
