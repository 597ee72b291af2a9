#!/bin/sh
# fresh_machine_check.sh: the README's two Quick start commands on a minimal Debian 12, as a
# new user's machine has it.  Makes a root with debootstrap (variant minbase) from the Debian
# archive, clones this repository's HEAD into it, and runs ./scripts/quickstart.sh then
# ./scripts/test.sh inside a chroot.  Needs root, debootstrap and the archive; 20-40 minutes
# on 2 cores.  Exit status: that of the first command that fails, 0 when both pass.
#
#   scripts/fresh_machine_check.sh [ROOT]     (default ROOT: /var/tmp/suspflow-fresh)
#
# The root is kept for inspection; remove it with `umount -R ROOT/proc ROOT/sys ROOT/dev; rm -rf ROOT`.
set -eu
cd "$(dirname "$0")/.."
root=${1:-/var/tmp/suspflow-fresh}
mirror=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
[ "$(id -u)" -eq 0 ] || { echo "fresh_machine_check: needs root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || { echo "fresh_machine_check: needs debootstrap (apt-get install debootstrap)" >&2; exit 2; }

if [ ! -x "$root/usr/bin/apt-get" ]; then
    echo "fresh_machine_check: debootstrap bookworm -> $root"
    debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.debootstrap.log" 2>&1 ||
        { echo "fresh_machine_check: debootstrap failed, see $root.debootstrap.log" >&2; exit 1; }
fi
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
cleanup() { for m in dev/pts dev sys proc; do umount "$root/$m" 2>/dev/null || true; done; }
trap cleanup EXIT INT TERM
mount -t proc proc "$root/proc"
mount -t sysfs sys "$root/sys"
mount --bind /dev "$root/dev"
mount --bind /dev/pts "$root/dev/pts"

# A clean clone needs git, which a minimal root lacks: bring HEAD as a bundle, clone it inside.
bundle="$root/tmp/suspflow.bundle"
git bundle create "$bundle" HEAD >/dev/null 2>&1
rm -rf "$root/root/suspflow"
chroot "$root" /bin/sh -c 'export DEBIAN_FRONTEND=noninteractive; command -v git >/dev/null ||
    { apt-get update -qq && apt-get install -y -qq --no-install-recommends git ca-certificates >/dev/null; }'
chroot "$root" git -c advice.detachedHead=false clone -q /tmp/suspflow.bundle /root/suspflow
echo "fresh_machine_check: ./scripts/quickstart.sh"
chroot "$root" /bin/sh -c 'cd /root/suspflow && ./scripts/quickstart.sh' >"$root.quickstart.log" 2>&1 ||
    { tail -20 "$root.quickstart.log"; echo "fresh_machine_check: quickstart failed ($root.quickstart.log)" >&2; exit 1; }
tail -2 "$root.quickstart.log"
echo "fresh_machine_check: ./scripts/test.sh"
chroot "$root" /bin/sh -c 'cd /root/suspflow && ./scripts/test.sh' >"$root.test.log" 2>&1 ||
    { grep -E "tests passed|Failed|\*\*\*" "$root.test.log" | tail -20; echo "fresh_machine_check: tests failed ($root.test.log)" >&2; exit 1; }
grep -E "tests passed" "$root.test.log"
echo "fresh_machine_check: both Quick start commands pass on a minimal Debian 12"
