#!/usr/bin/env bash
# Configures and builds parapick into BUILD_DIR (default: build/). Extra arguments go to cmake's
# configure step, e.g. scripts/build.sh -DPARAPICK_SANITIZE=address,undefined. TARGETS (space
# separated) builds only those targets and what they need.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-2}
# ccache keys on relative paths below the source tree, so clones in other folders share hits.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true}
# Precompiled headers (PARAPICK_PCH): ccache caches compiles that use them only with these.
export CCACHE_SLOPPINESS=${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}
# Ninja for a new build directory (it starts a target's compiles before the libraries it links are
# archived, which keeps both cores busy); an existing directory keeps the generator it was made with.
generator=()
if [[ ! -f $BUILD_DIR/CMakeCache.txt ]] && command -v ninja >/dev/null; then generator=(-G Ninja); fi
cmake -S . -B "$BUILD_DIR" "${generator[@]}" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}" "$@" >/dev/null
# Names separated by spaces or newlines (read alone would stop at the first line).
read -r -d '' -a targets <<<"${TARGETS:-}" || true
cmake --build "$BUILD_DIR" -j "$JOBS" ${targets[@]:+--target "${targets[@]}"}
