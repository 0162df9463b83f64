#!/usr/bin/env bash
# Fails when a tracked C++ file differs from what clang-format (the root .clang-format) makes of it,
# and names each such file with the first lines that would change. Fix with:
#   git ls-files '*.cpp' '*.hpp' | xargs clang-format -i
# The test command runs it first: a format slip costs seconds, not a CI run.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format-check: clang-format is not installed (scripts/install-deps.sh --test)" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
# One clang-format for the whole tree (seconds); only when it objects, one per file to name them.
if clang-format --dry-run -Werror "${files[@]}" >/dev/null 2>&1; then
  echo "format-check: ${#files[@]} files formatted ($(clang-format --version | sed 's/.*version \([0-9.]*\).*/clang-format \1/'))"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  if ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done
if ((${#bad[@]})); then
  echo "format-check: ${#bad[@]} of ${#files[@]} files are not formatted as .clang-format says:" >&2
  for f in "${bad[@]}"; do
    echo "  $f" >&2
    clang-format --dry-run "$f" 2>&1 | grep -m 3 "warning:" | sed 's/^/    /' >&2 || true
  done
  echo "format-check: fix with: git ls-files '*.cpp' '*.hpp' | xargs clang-format -i" >&2
fi
exit 1
