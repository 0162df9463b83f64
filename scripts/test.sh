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
  # -O1 -g1 (line tables only): the sanitizers' own advice, and under half the compile time of
  # -O2 -g with ASan and UBSan (69 s against 28 s for the detector), which was most of the CI time.
  BUILD_TYPE=Debug BUILD_DIR=build-sanitize scripts/build.sh -DPARAPICK_WERROR=ON -DPARAPICK_BUILD_TESTS=ON \
    -DPARAPICK_BUILD_BENCH=OFF -DPARAPICK_SANITIZE=address,undefined "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1"
  echo "== tests under sanitizers (unit and cli; the long grids ran above)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ctest --test-dir build-sanitize --output-on-failure -j 2 --timeout 900 -L "unit|cli"
fi
