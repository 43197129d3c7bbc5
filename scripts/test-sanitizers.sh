#!/usr/bin/env bash
# The whole test suite again in an AddressSanitizer + UndefinedBehaviorSanitizer
# build (build-asan/). The OIIO tools are not instrumented, so the integration
# test preloads the sanitizer runtimes into them (GTRI_TOOL_PRELOAD); leak
# checking stays on for the unit tests only (OIIO keeps some allocations until
# exit).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGTRI_SANITIZE=ON
cmake --build build-asan -j"$(nproc)"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ASAN_OPTIONS=detect_leaks=1 ctest --test-dir build-asan --output-on-failure -j2 -E 'integration_|Plugin\.'
ASAN_OPTIONS=detect_leaks=0 ctest --test-dir build-asan --output-on-failure -R 'Plugin\.'
GTRI_TOOL_PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libubsan.so)" ASAN_OPTIONS=detect_leaks=0 \
  ctest --test-dir build-asan --output-on-failure -R integration_oiio
