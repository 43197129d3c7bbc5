#!/usr/bin/env bash
# The main job: install, build, compress the bundled camera image to 0.2 bpp
# through oiiotool and print size, rate and PSNR.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh >/dev/null
export OIIO_LIBRARY_PATH="$PWD/build/plugin"
BPP="${1:-0.2}"
oiiotool testimages/camera.png --attrib gtri:bpp "$BPP" -o build/camera.gtri
bytes=$(stat -c %s build/camera.gtri)
psnr=$(idiff testimages/camera.png build/camera.gtri 2>&1 | awk '/Peak SNR/ {print $4}' || true)
echo "camera.png 512x512 -> build/camera.gtri: $bytes bytes, $(awk -v b="$bytes" 'BEGIN {printf "%.4f", b*8/(512*512)}') bpp, PSNR $psnr dB"
iinfo -v build/camera.gtri | grep -E '^ +gtri:(vertex_count|triangle_count|flip_count|file_bpp|texture_bytes)'
