#!/usr/bin/env bash
# Configures and builds parapick into BUILD_DIR (default: build/). Extra arguments go to cmake's
# configure step, e.g. scripts/build.sh -DPARAPICK_SANITIZE=address,undefined
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-2}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-RelWithDebInfo} "$@" >/dev/null
cmake --build "$BUILD_DIR" -j "$JOBS"
