#!/usr/bin/env bash
# Where the parts land, by the simulation's truth: the demo job of N cycles (default 4) in dry run,
# in the shipped cell and a harsh one (hand-eye 3.5 mm / 1.7 degrees off, arm 1 %, noise 4, blur
# 1.2), with placement.equal_view and placement.learn on and off, strategies fast and paper; and how
# far the look after release (seen) is from the truth. Prints figures; asserts nothing. Usage: bench/placement.sh [PARAPICK [CYCLES]]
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
printf '%-8s %-6s %-5s %-5s %5s %8s %8s %9s %9s %8s %9s %9s\n' cell strategy equal learn ok "mean mm" "max mm" "c>=2 max" "c>=3 max" "max deg" "seen-true" "seen max"
for cell in default harsh; do
  for strategy in fast paper; do
    for combo in "true true" "true false" "false true" "false false"; do
      read -r ev learn <<<"$combo"
      c="$TMP/$cell-$ev-$learn.yaml"
      sed -e "s/^  equal_view: .*/  equal_view: $ev/" -e "/^placement:/,/^[a-z]/ s/^  learn: .*/  learn: $learn/" "$TMP/$cell.yaml" >"$c"
      grep -q "^  equal_view: $ev" "$c" && grep -q "^  learn: $learn" "$c" ||
        { echo "bench/placement.sh: no placement.equal_view or placement.learn in config/cell.yaml" >&2; exit 1; }
      rm -f "$TMP/s.json"
      "$PARAPICK" run "$TMP/job.yaml" --cell "$c" --dry-run --strategy "$strategy" --summary-json "$TMP/s.json" >/dev/null 2>&1 || true
      /usr/bin/python3 - "$TMP/s.json" "$cell" "$strategy" "$ev" "$learn" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
ops = d["operations"]
places = [o["place"] for o in ops]
mm = [p["placed_error_mm"] for p in places if "placed_error_mm" in p]
deg = [abs(p["placed_yaw_deg"]) for p in places if "placed_yaw_deg" in p]
def late(c):
    return [o["place"]["placed_error_mm"] for o in ops if o["cycle"] >= c - 1 and "placed_error_mm" in o["place"]]
seen = [math.dist(p["measured_offset_xy_mm"], p["placed_offset_xy_mm"]) for p in places
        if "measured_offset_xy_mm" in p and "placed_offset_xy_mm" in p]
nan = float("nan")
print(f"{sys.argv[2]:<8} {sys.argv[3]:<6} {sys.argv[4]:<5} {sys.argv[5]:<5} {d['totals']['succeeded']:>2}/{len(ops):<2} "
      f"{sum(mm) / max(1, len(mm)):>8.3f} {max(mm, default=nan):>8.3f} {max(late(2), default=nan):>9.3f} "
      f"{max(late(3), default=nan):>9.3f} {max(deg, default=nan):>8.3f} {sum(seen) / max(1, len(seen)):>9.3f} "
      f"{max(seen, default=nan):>9.3f}")
PY
    done
  done
done
