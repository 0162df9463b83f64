#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds with warnings as errors, runs every test
# (the "long" grids included), then rebuilds the fast suites under AddressSanitizer and
# UndefinedBehaviorSanitizer and runs them again. Extra arguments go to the first ctest run.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --test

echo "== build (RelWithDebInfo, -Werror)"
BUILD_DIR=build scripts/build.sh -DPARAPICK_WERROR=ON -DPARAPICK_BUILD_TESTS=ON -DPARAPICK_BUILD_BENCH=ON
echo "== tests"
ctest --test-dir build --output-on-failure -j 2 --timeout 900 "$@"

if [[ ${PARAPICK_SKIP_SANITIZERS:-0} != 1 ]]; then
  echo "== build (address,undefined sanitizers)"
  BUILD_DIR=build-sanitize scripts/build.sh -DPARAPICK_WERROR=ON -DPARAPICK_BUILD_TESTS=ON -DPARAPICK_BUILD_BENCH=OFF \
    -DPARAPICK_SANITIZE=address,undefined
  echo "== tests under sanitizers (unit and cli; the long grids ran above)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ctest --test-dir build-sanitize --output-on-failure -j 2 --timeout 900 -L "unit|cli"
fi
