#!/usr/bin/env bash
# Install, build, run every test (unit tests and the oiiotool/iinfo/idiff
# integration tests). This is what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2
