#!/usr/bin/env bash
# Runs every benchmark and rewrites bench/RESULTS.md. Needs a build in ./build
# and the reference encoders (installed here if missing).
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
need=()
for p in python3-numpy python3-matplotlib python3-openimageio libopenjp2-tools libopenjp2-7-dev webp libavif-bin libjxl-tools imagemagick; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ "${#need[@]}" -gt 0 ]; then $SUDO apt-get update -q && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "${need[@]}"; fi
export GTRI_PLUGIN_DIR="$PWD/build/plugin"
/usr/bin/python3 bench/rd_bench.py "$@"
/usr/bin/python3 bench/fig_bench.py
/usr/bin/python3 bench/wireframe_bench.py
/usr/bin/python3 bench/structure_bench.py
heldout=$(mktemp -d)
/usr/bin/python3 bench/make_heldout.py "$heldout"
/usr/bin/python3 bench/rd_bench.py --codecs gtri,j2k,avif,avif2 --corpus "$heldout" --out "$heldout" \
  --images chart2.png,pie.png,icon.png,lineart.png,cartoon.png
cp "$heldout/rd_results.csv" bench/heldout_results.csv
photos=$(mktemp -d)
/usr/bin/python3 bench/make_heldout_photos.py "$photos"
/usr/bin/python3 bench/rd_bench.py --codecs gtri,j2k --corpus "$photos" --out "$photos" \
  --images chelsea.png,coins.png,grass.png,rubberwhale.png,baboon.png,fruits.png
cp "$photos/rd_results.csv" bench/heldout_photo_results.csv
/usr/bin/python3 bench/resample_bench.py
/usr/bin/python3 bench/report.py "bash bench/run_all.sh $*"
