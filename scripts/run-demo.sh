#!/usr/bin/env bash
# Runs the demo with an already built parapick (build/bin/parapick, or $PARAPICK): a dry run of the
# demo job against the simulated cell, then one frame of the vision core on its own.
set -euo pipefail
cd "$(dirname "$0")/.."
PARAPICK=${PARAPICK:-build/bin/parapick}
OUT=${OUT:-out/demo}
mkdir -p "$OUT"
echo "== parapick run   (the embedded demo: config/jobs/demo.yaml with config/cell.yaml, dry run)"
status=0
"$PARAPICK" run --summary-json "$OUT/summary.json" --log-dir "$OUT/logs" || status=$?
echo
echo "== the vision core on one rendered frame"
"$PARAPICK" render config/scenes/demo.yaml --out "$OUT/frame.png" --truth "$OUT/truth.json"
"$PARAPICK" detect "$OUT/frame.png" --cell config/cell.yaml --job config/jobs/demo.yaml \
  --marker square --overlay "$OUT/overlay-square.png" || status=$?
echo
echo "summary, event log, frame, ground truth and overlay are in $OUT/"
exit $status
