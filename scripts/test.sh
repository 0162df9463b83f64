#!/usr/bin/env bash
# The whole test suite, every test run once or more, in three builds with warnings as errors:
# 1. the release build (what ships): the product, the benchmarks, and the tests that need its
#    speed or its plain binary: the "long" grids, the command lines (run, robot, review with its
#    HTML report in Chromium), the daemon's restarts and Prometheus, the systemd unit and sandbox
#    (labels long, release, sandbox);
# 2. AddressSanitizer and UndefinedBehaviorSanitizer: every unit test (no program is built there:
#    the app's compile under ASan cost over two minutes of the twenty, and the command lines'
#    code below the app is what the unit tests run);
# 3. ThreadSanitizer: the multi-threaded parts (the daemon's scenarios, the HIWIN driver and its
#    Modbus client, the frame grabber, the review's readers). The detector and the renderer are
#    not instrumented there (cmake/ParapickTargets.cmake, parapick_hot_code).
# The unit tests ran in the release build as well until the test command had to fit in 20 minutes
# on a new machine: they cost 2-3 minutes there and found nothing the sanitized run did not.
# PARAPICK_FULL_RELEASE=1 builds and runs every test in the release build too. Extra arguments go to
# the first ctest run.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
stage() { printf '== %s  (%d min %02d s in)\n' "$1" $(((SECONDS - start) / 60)) $(((SECONDS - start) % 60)); }
# Where the Python end-to-end tests spent their time, passing or not (ctest prints a passing test's
# output only to its log): a test that took 339 s on CI and 45 s here said nothing of why.
timings() { grep -h "slowest steps" "$1/Testing/Temporary/LastTest.log" 2>/dev/null || true; }
scripts/install-deps.sh --test
stage "format check (clang-format, the root .clang-format)"
scripts/format-check.sh

# The test executables (from tests/CMakeLists.txt) and the programs the CLI and daemon tests run.
# A call may end after the name (its files on the next lines): the name alone is matched.
unit_targets() { sed -n 's/^parapick_unit_test(\([a-z_]*\)\([ )].*\)\{0,1\}$/\1/p' tests/CMakeLists.txt | grep -v _long_test; }
long_targets() { sed -n 's/^parapick_unit_test(\([a-z_]*_long_test\) .*/\1/p' tests/CMakeLists.txt; }
bench_targets() { sed -n 's/^add_executable(\([a-z_]*\) .*/\1/p' bench/CMakeLists.txt; }

rc=0
if [[ ${PARAPICK_FULL_RELEASE:-0} == 1 ]]; then
  stage "build (RelWithDebInfo, -Werror, everything)"
  BUILD_DIR=build scripts/build.sh -DPARAPICK_WERROR=ON -DPARAPICK_BUILD_TESTS=ON -DPARAPICK_BUILD_BENCH=ON
  stage "tests (all)"
  ctest --test-dir build --output-on-failure -j 2 --timeout 900 "$@" || rc=$?
else
  stage "build (RelWithDebInfo, -Werror: the product, the benchmarks, the long grids)"
  TARGETS="parapick parapick-fake-hiwin $(long_targets) $(bench_targets)" BUILD_DIR=build scripts/build.sh \
    -DPARAPICK_WERROR=ON -DPARAPICK_BUILD_TESTS=ON -DPARAPICK_BUILD_BENCH=ON
  stage "tests (the long grids, the command line, the daemon's restarts, the sandbox)"
  ctest --test-dir build --output-on-failure -j 2 --timeout 900 -L "long|release|sandbox" "$@" || rc=$?
fi
timings build
((rc == 0)) || exit "$rc"

if [[ ${PARAPICK_SKIP_SANITIZERS:-0} == 1 ]]; then exit 0; fi

# A sanitizer report in a process a test started (a daemon under the Python harness, say) may not
# fail that test by itself: every report also goes to a file, and any file fails the run.
reports_fail() {  # DIR
  if compgen -G "$1/*" >/dev/null; then
    stage "sanitizer reports in $1:"
    head -c 20000 "$1"/*
    return 1
  fi
}
# -O1 -g1 (line tables only): the sanitizers' own advice, and under half the compile time of
# -O2 -g with ASan and UBSan (69 s against 28 s for the detector). A test executable runs whole or
# in shards there, not a process per case (tests/CMakeLists.txt, PARAPICK_TEST_PER_CASE): a
# sanitized process costs up to half a second to start.
sanitized() {  # BUILD_DIR SANITIZERS TARGETS...
  local dir=$1 sanitizers=$2
  shift 2
  TARGETS="$*" BUILD_TYPE=Debug BUILD_DIR=$dir scripts/build.sh -DPARAPICK_WERROR=ON -DPARAPICK_BUILD_TESTS=ON \
    -DPARAPICK_BUILD_BENCH=OFF "-DPARAPICK_SANITIZE=$sanitizers" "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" \
    -DPARAPICK_TEST_PER_CASE=OFF
  rm -rf "$dir/reports" && mkdir -p "$dir/reports"
}

stage "build (address,undefined sanitizers)"
sanitized build-sanitize address,undefined $(unit_targets)
stage "tests under ASan and UBSan (unit; the long grids and the command lines ran above, the daemon's under TSan"
echo "   below, the sandbox's with the release build only: LeakSanitizer needs ptrace, which the unit's filter refuses)"
# The reports go to files, not to the test's output: they are printed whether the tests pass or not.
rc=0
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:log_path=$PWD/build-sanitize/reports/asan \
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:log_path=$PWD/build-sanitize/reports/ubsan \
  ctest --test-dir build-sanitize --output-on-failure -j 2 --timeout 900 -L "unit" -LE "daemon|sandbox|release" || rc=$?
timings build-sanitize
reports_fail build-sanitize/reports || rc=1
((rc == 0)) || exit "$rc"

# Not thread,undefined: with GCC 12 the pair reported races inside Asio's accept with "failed to
# restore the stack" on every daemon and Modbus client test, which TSan alone does not.
stage "build (thread sanitizer: the multi-threaded parts, the daemon among them)"
sanitized build-tsan thread $(sed -n 's/^parapick_unit_test(\([a-z_]*\) .*LABEL unit-threads.*/\1/p' tests/CMakeLists.txt) \
  parapick parapick-fake-hiwin
stage "tests under TSan"
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp:log_path=$PWD/build-tsan/reports/tsan \
  ctest --test-dir build-tsan --output-on-failure -j 2 --timeout 900 -L threads || rc=$?
timings build-tsan
reports_fail build-tsan/reports || rc=1
stage "done"
exit "$rc"
