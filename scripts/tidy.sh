#!/usr/bin/env bash
# clang-tidy with the root .clang-tidy over the product's sources (lib/, drivers/, app/): the
# checks the tree is kept clean of (bugprone, performance, naming). Any finding fails (the
# configuration makes every warning an error). Not a stage of the test command: at about 10 s of
# CPU per file it would add some 15 minutes on two cores; run it before a change that touches many
# files, or with FILES="lib/x.cpp drivers/y.cpp" for the files you changed.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-tidy >/dev/null || { echo "tidy: clang-tidy is not installed (apt-get install clang-tidy)" >&2; exit 1; }
# A compile database of single files (no unity batches, no precompiled header): what clang-tidy
# needs to see each file as it is. Configuring writes the generated headers; nothing is built.
BUILD_DIR=${BUILD_DIR:-build-tidy}
cmake -S . -B "$BUILD_DIR" -DPARAPICK_UNITY=OFF -DPARAPICK_PCH=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DPARAPICK_BUILD_TESTS=OFF -DPARAPICK_BUILD_BENCH=OFF >/dev/null
if [[ -n ${FILES:-} ]]; then
  read -r -a files <<<"$FILES"
else
  mapfile -t files < <(git ls-files 'lib/*.cpp' 'drivers/*.cpp' 'app/*.cpp')
fi
echo "tidy: ${#files[@]} files, $(clang-tidy --version | sed -n 's/.*version \([0-9.]*\).*/clang-tidy \1/p')"
printf '%s\n' "${files[@]}" | xargs -P "${JOBS:-2}" -n 4 clang-tidy -p "$BUILD_DIR" --quiet 2>/dev/null
echo "tidy: clean"
