#!/bin/sh
# install-deps.sh: install suspflow's build and runtime dependencies from Debian 12 packages.
# Idempotent: when every package is already installed it returns at once without apt-get.
set -eu

packages="build-essential cmake pkg-config git ca-certificates \
libeigen3-dev libtbb-dev libsuitesparse-dev libopenblas0-pthread libopenblas-dev \
librandom123-dev libgtest-dev googletest libbenchmark-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev \
python3 python3-venv python3-pip python3-numpy python3-matplotlib parallel \
python3-ase python3-gsd python3-mdanalysis python3-pytest python3-dev pybind11-dev"

missing=""
for p in $packages; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing:$missing"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
