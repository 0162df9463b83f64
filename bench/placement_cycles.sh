#!/usr/bin/env bash
# Where the parts land, cycle by cycle, by the simulation's truth: the demo job of N cycles (default
# 8) in dry run with the shipped cell (equal view and learning on, as shipped) or the harsh one of
# bench/placement.sh, over several sim seeds (default 1-5), two at a time. Per cycle: the mean and
# the worst placed error over the seeds' 3 parts; then cycles 2 on, and the look after release
# against the truth. Prints figures; asserts nothing.
# Usage: bench/placement_cycles.sh [PARAPICK [CYCLES [default|harsh [SEEDS...]]]]
set -euo pipefail
cd "$(dirname "$0")/.."
PARAPICK=${1:-build/bin/parapick}
CYCLES=${2:-8}
CELL=${3:-default}
shift $(($# < 3 ? $# : 3))
SEEDS=("$@")
((${#SEEDS[@]})) || SEEDS=(1 2 3 4 5)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
sed "s/^cycles: 1$/cycles: $CYCLES/" config/jobs/demo.yaml >"$TMP/job.yaml"
case $CELL in
  default) EDIT=(-e 's/^//') ;;
  harsh) EDIT=(-e 's/^  hand_eye_error: .*/  hand_eye_error: {xyz_mm: [2.0, -2.0, 2.0], abc_deg: [1.0, -1.0, 1.0]}/'
               -e 's/kinematic_error: {scale: 0.005,/kinematic_error: {scale: 0.01,/'
               -e 's/blur_sigma_px: 0.7, noise_sigma: 2.0,/blur_sigma_px: 1.2, noise_sigma: 4.0,/') ;;
  *) echo "bench/placement_cycles.sh: the cell is 'default' or 'harsh', not '$CELL'" >&2; exit 2 ;;
esac
running=0
for seed in "${SEEDS[@]}"; do
  c="$TMP/cell-$seed.yaml"
  sed "${EDIT[@]}" -e "/^sim:/,\$ s/^  seed: 1$/  seed: $seed/" config/cell.yaml >"$c"
  grep -q "^  seed: $seed$" "$c" || { echo "bench/placement_cycles.sh: no sim seed in config/cell.yaml" >&2; exit 1; }
  [[ $CELL == default ]] || ! grep -q "kinematic_error: {scale: 0.005," "$c" ||
    { echo "bench/placement_cycles.sh: the harsh edits did not apply" >&2; exit 1; }
  "$PARAPICK" run "$TMP/job.yaml" --cell "$c" --dry-run --summary-json "$TMP/s-$seed.json" >/dev/null 2>&1 &
  if ((++running == 2)); then wait; running=0; fi
done
wait
/usr/bin/python3 - "$CELL" "$TMP"/s-*.json <<'PY'
import collections, json, math, sys
by, seen = collections.defaultdict(list), []
for path in sys.argv[2:]:
    for o in json.load(open(path))["operations"]:
        p = o["place"]
        if "placed_error_mm" in p:
            by[o["cycle"] + 1].append(p["placed_error_mm"])
        if "measured_offset_xy_mm" in p and "placed_offset_xy_mm" in p:
            seen.append(math.dist(p["measured_offset_xy_mm"], p["placed_offset_xy_mm"]))
print(f"{sys.argv[1]} cell, {len(sys.argv) - 2} seeds; placed error by the truth, mm")
print("cycle   n   mean    max")
for c in sorted(by):
    print(f"{c:>5} {len(by[c]):>3} {sum(by[c]) / len(by[c]):>6.3f} {max(by[c]):>6.3f}")
late = [v for c in by if c >= 2 for v in by[c]]
if late:
    print(f"cycles 2 on: mean {sum(late) / len(late):.3f}, max {max(late):.3f}")
if seen:
    print(f"the look after release against the truth: mean {sum(seen) / len(seen):.3f}, max {max(seen):.3f}")
PY
