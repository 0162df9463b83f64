#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds (warnings are errors), and runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build} scripts/build.sh -DPARAPICK_WERROR=ON -DPARAPICK_BUILD_TESTS=ON -DPARAPICK_BUILD_BENCH=ON
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j 2 --timeout 600 "$@"
