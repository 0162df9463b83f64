#!/usr/bin/env bash
# Where the parts land, by the simulation's truth: the demo job of N cycles (default 4) in dry run,
# in the shipped cell and a harsh one (hand-eye 3.5 mm / 1.7 degrees off, arm 1 %, noise 4, blur
# 1.2), with placement.equal_view on and off, strategies fast and paper. Prints figures; asserts
# nothing. Usage: bench/placement.sh [PARAPICK [CYCLES]]
set -euo pipefail
cd "$(dirname "$0")/.."
PARAPICK=${1:-build/bin/parapick}
CYCLES=${2:-4}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
sed "s/^cycles: 1$/cycles: $CYCLES/" config/jobs/demo.yaml >"$TMP/job.yaml"
cp config/cell.yaml "$TMP/default.yaml"
sed -e 's/^  hand_eye_error: .*/  hand_eye_error: {xyz_mm: [2.0, -2.0, 2.0], abc_deg: [1.0, -1.0, 1.0]}/' \
    -e 's/kinematic_error: {scale: 0.005,/kinematic_error: {scale: 0.01,/' \
    -e 's/blur_sigma_px: 0.7, noise_sigma: 2.0,/blur_sigma_px: 1.2, noise_sigma: 4.0,/' config/cell.yaml >"$TMP/harsh.yaml"
cmp -s config/cell.yaml "$TMP/harsh.yaml" && { echo "bench/placement.sh: the harsh edits did not apply" >&2; exit 1; }
printf '%-8s %-6s %-11s %5s %10s %10s %10s %12s\n' cell strategy equal_view ok "mean mm" "max mm" "max deg" "cycle>=2 max"
for cell in default harsh; do
  for strategy in fast paper; do
    for ev in true false; do
      c="$TMP/$cell-$ev.yaml"
      sed "s/^  equal_view: .*/  equal_view: $ev/" "$TMP/$cell.yaml" >"$c"
      grep -q "^  equal_view: $ev" "$c" || { echo "bench/placement.sh: no placement.equal_view in config/cell.yaml" >&2; exit 1; }
      rm -f "$TMP/s.json"
      "$PARAPICK" run "$TMP/job.yaml" --cell "$c" --dry-run --strategy "$strategy" --summary-json "$TMP/s.json" >/dev/null 2>&1 || true
      /usr/bin/python3 - "$TMP/s.json" "$cell" "$strategy" "$ev" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
ops = d["operations"]
mm = [o["place"]["placed_error_mm"] for o in ops if "placed_error_mm" in o["place"]]
deg = [abs(o["place"]["placed_yaw_deg"]) for o in ops if "placed_yaw_deg" in o["place"]]
late = [o["place"]["placed_error_mm"] for o in ops if o["cycle"] >= 1 and "placed_error_mm" in o["place"]]
print(f"{sys.argv[2]:<8} {sys.argv[3]:<6} {sys.argv[4]:<11} {d['totals']['succeeded']:>2}/{len(ops):<2} "
      f"{sum(mm) / max(1, len(mm)):>10.3f} {max(mm, default=float('nan')):>10.3f} {max(deg, default=float('nan')):>10.3f} "
      f"{max(late, default=float('nan')):>12.3f}")
PY
    done
  done
done
