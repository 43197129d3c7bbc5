#!/usr/bin/env bash
# Runs the real `iv` under Xvfb on a .gtri file, takes a screenshot and checks
# that the window shows the decoded image (and, with GTRI_WIREFRAME=1, the
# image with its triangulation drawn over it).
# usage: iv_screenshot.sh PLUGIN_DIR IMAGE WORK_DIR
set -euo pipefail
PLUGIN_DIR=$1; IMAGE=$2; WORK=$3
HERE=$(cd "$(dirname "$0")" && pwd)
for tool in Xvfb xwd iv; do
    command -v "$tool" >/dev/null || { echo "missing $tool (scripts/install-deps.sh installs it)"; exit 1; }
done
export OIIO_LIBRARY_PATH=$PLUGIN_DIR${OIIO_LIBRARY_PATH:+:$OIIO_LIBRARY_PATH}
mkdir -p "$WORK"; cd "$WORK"
export XDG_RUNTIME_DIR=$WORK/xdg; mkdir -p "$XDG_RUNTIME_DIR"; chmod 700 "$XDG_RUNTIME_DIR"

# A small image, so iv shows it whole at 1:1.
oiiotool "$IMAGE" --cut 256x192+128+64 --ch 0 -o src.png
oiiotool src.png --attrib gtri:bpp 0.5 -o shown.gtri
# iv (OIIO 2.4, gamma 1) puts the linearised values of an sRGB-tagged image
# on screen, the same for a PNG as for a .gtri: expect what it would show.
oiiotool shown.gtri --colorconvert sRGB linear -d uint8 -o expected.png
oiiotool --iconfig gtri:wireframe 1 shown.gtri --colorconvert sRGB linear -d uint8 -o expected_wire.png

Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp 3>display.txt 2>xvfb.log &
XVFB=$!
IV=""
stop() { kill -9 "$1" 2>/dev/null || true; wait "$1" 2>/dev/null || true; }
cleanup() { [ -n "$IV" ] && stop "$IV"; stop "$XVFB"; }
trap cleanup EXIT
for _ in $(seq 50); do [ -s display.txt ] && break; sleep 0.1; done
export DISPLAY=:$(cat display.txt)

shot() {  # shot NAME EXPECTED [env...]: start iv, wait for it to draw, compare
    local name=$1 expected=$2; shift 2
    env "$@" iv -F shown.gtri >"iv_$name.log" 2>&1 &
    IV=$!
    local ok=1
    for _ in $(seq 30); do  # up to 15 s for the window to show the image
        sleep 0.5
        xwd -root -silent >"$name.xwd"
        if /usr/bin/python3 "$HERE/find_in_screenshot.py" "$name.xwd" "$expected" 35 >"match_$name.txt" 2>&1; then
            ok=0; break
        fi
    done
    stop "$IV"; IV=""
    cat "match_$name.txt"
    return $ok
}
shot plain expected.png GTRI_WIREFRAME=0
shot wire expected_wire.png GTRI_WIREFRAME=1
# The wireframe view must differ from the plain one, else the check above
# could not tell them apart.
/usr/bin/python3 - <<'PY'
import OpenImageIO as oiio, numpy as np, sys
a = oiio.ImageBuf("expected.png").get_pixels(oiio.FLOAT)
b = oiio.ImageBuf("expected_wire.png").get_pixels(oiio.FLOAT)
changed = float(np.mean(np.abs(a - b) > 0.1))
print(f"wireframe changes {changed:.1%} of the pixels")
sys.exit(0 if changed > 0.02 else 1)
PY
echo "iv shows the .gtri image and its wireframe"
