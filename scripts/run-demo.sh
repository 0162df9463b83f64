#!/usr/bin/env bash
# Runs the demo with an already built parapick (build/bin/parapick, or $PARAPICK).
set -euo pipefail
cd "$(dirname "$0")/.."
PARAPICK=${PARAPICK:-build/bin/parapick}
OUT=${OUT:-out/demo}
mkdir -p "$OUT"
"$PARAPICK" render config/scenes/demo.yaml --out "$OUT/frame.png" --truth "$OUT/truth.json"
status=0
for marker in square rectangle skewed keyed; do
  echo
  "$PARAPICK" detect "$OUT/frame.png" --cell config/cell.yaml --job config/jobs/demo.yaml \
    --marker "$marker" --overlay "$OUT/overlay-$marker.png" || status=$?
done
echo
echo "frame, ground truth and overlays are in $OUT/"
exit $status
