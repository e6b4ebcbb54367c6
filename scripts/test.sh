#!/usr/bin/env bash
# The whole test suite: set up, build Release and run every test, then build
# with ASan+UBSan (-DRELNAV_SANITIZE=ON) and run it again. --fast skips the
# sanitizer pass.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
jobs="$(nproc)"

scripts/setup.sh build
ctest --test-dir build --output-on-failure -j"$jobs"

if [ "${1:-}" != "--fast" ]; then
  scripts/setup.sh build-sanitize -DRELNAV_SANITIZE=ON -DRELNAV_BUILD_BENCH=OFF
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs"
fi
