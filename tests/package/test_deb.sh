#!/usr/bin/env bash
# Builds the Debian package (cpack -G DEB in the build directory), installs
# it, and checks from a clean login shell -- no OIIO_LIBRARY_PATH, nothing set
# by hand -- that iinfo and oiiotool read a .gtri file. Removes the package
# afterwards. Needs root (or passwordless sudo): it changes the system.
# usage: test_deb.sh BUILD_DIR TESTIMAGES  (exit 77: skipped, no root)
set -euo pipefail
BUILD=$1; IMAGES=$2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    if sudo -n true 2>/dev/null; then SUDO="sudo -n"; else echo "skipped: needs root"; exit 77; fi
fi
if dpkg-query -W -f='${Status}' gtri 2>/dev/null | grep -q "install ok installed"; then
    echo "a gtri package is already installed; not touching it"; exit 1
fi
WORK=$(mktemp -d)
cleanup() { $SUDO dpkg -P gtri >/dev/null 2>&1 || true; rm -rf "$WORK"; }
trap cleanup EXIT

(cd "$BUILD" && cpack -G DEB -B "$WORK/pkg" >/dev/null)
DEB=$(ls "$WORK"/pkg/gtri_*.deb)
echo "package: $(basename "$DEB")"
dpkg-deb -c "$DEB" >"$WORK/contents.txt"
grep -q '/plugins/gtri.imageio.so$' "$WORK/contents.txt" || { echo "plugin missing from the package"; exit 1; }
grep -q './etc/profile.d/gtri.sh$' "$WORK/contents.txt" || { echo "profile.d script missing"; exit 1; }
$SUDO dpkg -i "$DEB" >/dev/null

# A .gtri written with the build tree's plugin, read by the installed one.
OIIO_LIBRARY_PATH="$BUILD/plugin" oiiotool "$IMAGES/phantom.png" --attrib gtri:vertices 400 -o "$WORK/p.gtri"
chmod -R a+rX "$WORK"
clean_login() { env -i HOME="$HOME" USER="${USER:-root}" TERM=dumb PATH=/usr/bin:/bin bash -l -c "$1"; }
clean_login "iinfo -v '$WORK/p.gtri'" >"$WORK/info.txt" 2>&1 || { cat "$WORK/info.txt"; exit 1; }
grep -q 'gtri:vertex_count: 400' "$WORK/info.txt" || { echo "iinfo did not read the codec figures:"; cat "$WORK/info.txt"; exit 1; }
clean_login "oiiotool '$WORK/p.gtri' -o '$WORK/p.png' && oiiotool --help | grep -q '^Input formats.*gtri'" \
    || { echo "oiiotool in a login shell did not find the plugin"; exit 1; }
# Without the profile script the same shell must not find it: the package's
# script, not something else on this machine, is what makes it work.
env -i HOME="$HOME" PATH=/usr/bin:/bin bash --norc --noprofile -c "iinfo '$WORK/p.gtri'" >/dev/null 2>&1 \
    && { echo "the plugin was found without the profile script: test cannot tell"; exit 1; }
echo "installed package: iinfo and oiiotool read .gtri from a clean login shell"
