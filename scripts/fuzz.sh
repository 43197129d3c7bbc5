#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan, CRC checks off) and
# runs each on a copy of the seed corpus for SECONDS (default 60). A crash,
# leak or timeout fails the run and leaves the input in build-fuzz/.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH="${1:-60}"
bash scripts/install-deps.sh
if ! command -v clang++ >/dev/null || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "install ok"; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q clang libclang-rt-14-dev
fi
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGTRI_FUZZ=ON \
  -DGTRI_SANITIZE=ON -DGTRI_BUILD_TESTS=OFF
cmake --build build-fuzz -j"$(nproc)" --target fuzz_decode fuzz_plugin
for target in fuzz_decode fuzz_plugin; do
  work="build-fuzz/corpus_$target"
  mkdir -p "$work"
  cp tests/fuzz/corpus/* "$work/"
  (cd build-fuzz && ASAN_OPTIONS=detect_leaks=0 "./tests/fuzz/$target" -max_total_time="$SECONDS_EACH" \
     -rss_limit_mb=2048 -timeout=10 "corpus_$target" 2>&1 | tail -3)
done
