#!/bin/sh
# self_contained_run_folder_test.sh BUILD_DIR: a run started from a configuration file keeps a
# copy in its folder, so RUN/scene.toml reproduces the run after the original file is gone:
# --check passes, a new run from it writes the same time series bitwise, and --resume with it
# accepts the checkpoint the first run wrote.
set -eu
build=$(cd "$1" && pwd)
shear="$build/apps/suspflow-shear"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
fail() { echo "FAIL: $*"; exit 1; }

"$build/apps/suspflow-init" --n 100 --phi 0.5 --seed 3 --out conf.txt >/dev/null 2>&1
"$shear" --config conf.txt --strain 0.04 --threads 1 --set output.checkpoint_interval=0.01 --out first >/dev/null 2>&1
cmp -s conf.txt first/configuration.txt || fail "first/configuration.txt is not a byte copy of conf.txt"
grep -qx 'config = "configuration.txt"' first/scene.toml || fail "first/scene.toml does not name its copy: $(grep config first/scene.toml)"
rm conf.txt

out=$("$shear" first/scene.toml --check --out again 2>&1) || fail "--check of first/scene.toml: $out"
"$shear" first/scene.toml --out again >/dev/null 2>&1 || fail "rerun from first/scene.toml"
cmp -s first/timeseries.tsv again/timeseries.tsv || fail "the rerun's time series differs from the first run's"
cmp -s first/configuration.txt again/configuration.txt || fail "the rerun's copy differs"

# The checkpoint of an interrupted run from the configuration belongs to the run folder's scene
# too, however the folder is spelled (here by its absolute path, where the run had a relative one).
"$build/apps/suspflow-init" --n 100 --phi 0.5 --seed 3 --out conf.txt >/dev/null 2>&1
"$shear" --config conf.txt --strain 0.3 --threads 1 --set output.checkpoint_interval=0.01 --out cut >/dev/null 2>&1 &
pid=$!
while [ ! -f cut/checkpoint.bin ] && kill -0 "$pid" 2>/dev/null; do sleep 0.02; done   # its first checkpoint
kill -INT "$pid" 2>/dev/null || true
rc=0; wait "$pid" || rc=$?
[ "$rc" -eq 75 ] || fail "the interrupted run exited $rc, not 75"
rm conf.txt
out=$("$shear" "$tmp/cut/scene.toml" --resume --out "$tmp/cut" 2>&1) || fail "--resume with cut/scene.toml: $out"
"$shear" cut/scene.toml --out whole >/dev/null 2>&1 || fail "uninterrupted run from cut/scene.toml"
cmp -s cut/timeseries.tsv whole/timeseries.tsv || fail "the resumed time series differs from the uninterrupted one"
echo "self-contained: --check, rerun and resume from the run folder's scene"
