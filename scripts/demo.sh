#!/usr/bin/env bash
# The demo: installs what is missing, builds, renders the demo scene and detects every marker in it,
# printing each result and writing overlays to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh -DPARAPICK_BUILD_TESTS=OFF -DPARAPICK_BUILD_BENCH=OFF
exec scripts/run-demo.sh
