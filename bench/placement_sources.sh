#!/usr/bin/env bash
# What the placed error and the look after release's error are made of: the demo job of N cycles
# (default 4) in dry run with the shipped cell (strategy fast, equal view and learning on), over
# several sim seeds, first as shipped, then with one source of error at a time switched off in the
# simulated cell: the arm's scale error, its pose-dependent orientation error, its repeatability,
# the hand-eye error. Prints figures; asserts nothing.
# Usage: bench/placement_sources.sh [PARAPICK [CYCLES [SEEDS...]]]
set -euo pipefail
cd "$(dirname "$0")/.."
PARAPICK=${1:-build/bin/parapick}
CYCLES=${2:-4}
shift $(($# < 2 ? $# : 2))
SEEDS=("$@")
((${#SEEDS[@]})) || SEEDS=(1 2 3 4 5)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
sed "s/^cycles: 1$/cycles: $CYCLES/" config/jobs/demo.yaml >"$TMP/job.yaml"
kin=$(grep -o 'kinematic_error: {[^}]*}' config/cell.yaml)
[[ $kin == "kinematic_error: {scale: 0.005, rotation_deg_per_m: 0.5, repeat_mm: 0.01, repeat_deg: 0.005}" ]] ||
  { echo "bench/placement_sources.sh: config/cell.yaml's kinematic_error is not the one this script edits: $kin" >&2; exit 1; }
kin_with() { echo "s/kinematic_error: {[^}]*}/kinematic_error: {$1}/"; }
declare -A EDIT=(
  ["as shipped"]=""
  ["no arm scale error"]=$(kin_with "scale: 0, rotation_deg_per_m: 0.5, repeat_mm: 0.01, repeat_deg: 0.005")
  ["no arm orientation error"]=$(kin_with "scale: 0.005, rotation_deg_per_m: 0, repeat_mm: 0.01, repeat_deg: 0.005")
  ["no arm repeatability error"]=$(kin_with "scale: 0.005, rotation_deg_per_m: 0.5, repeat_mm: 0, repeat_deg: 0")
  ["no angular repeatability"]=$(kin_with "scale: 0.005, rotation_deg_per_m: 0.5, repeat_mm: 0.01, repeat_deg: 0")
  ["no arm error at all"]=$(kin_with "scale: 0, rotation_deg_per_m: 0, repeat_mm: 0, repeat_deg: 0")
  ["no hand-eye error"]="s/^  hand_eye_error: .*/  hand_eye_error: {xyz_mm: [0, 0, 0], abc_deg: [0, 0, 0]}/"
)
ORDER=("as shipped" "no arm scale error" "no arm orientation error" "no arm repeatability error"
       "no angular repeatability" "no arm error at all" "no hand-eye error")
printf '%-27s %5s %9s %9s %12s %9s %10s\n' "cell" seeds "c>=2 mean" "c>=2 max" "median worst" "seen-true" "seen max"
for name in "${ORDER[@]}"; do
  rm -f "$TMP"/s-*.json
  for seed in "${SEEDS[@]}"; do
    c="$TMP/cell.yaml"
    sed -e "${EDIT[$name]:-s/^//}" -e "/^sim:/,\$ s/^  seed: 1$/  seed: $seed/" config/cell.yaml >"$c"
    grep -q "^  seed: $seed$" "$c" || { echo "bench/placement_sources.sh: no sim seed in config/cell.yaml" >&2; exit 1; }
    [[ -z ${EDIT[$name]} ]] || ! cmp -s <(sed "/^sim:/,\$ s/^  seed: .*/  seed: 1/" "$c") config/cell.yaml ||
      { echo "bench/placement_sources.sh: the edit for '$name' did not apply" >&2; exit 1; }
    "$PARAPICK" run "$TMP/job.yaml" --cell "$c" --dry-run --summary-json "$TMP/s-$seed.json" >/dev/null 2>&1 || true
  done
  /usr/bin/python3 - "$name" "$TMP"/s-*.json <<'PY'
import json, math, sys
late, seen, worst = [], [], []
for path in sys.argv[2:]:
    ops = json.load(open(path))["operations"]
    mine = [o["place"]["placed_error_mm"] for o in ops if o["cycle"] >= 1 and "placed_error_mm" in o["place"]]
    late += mine
    worst.append(max(mine, default=float("nan")))
    seen += [math.dist(o["place"]["measured_offset_xy_mm"], o["place"]["placed_offset_xy_mm"]) for o in ops
             if "measured_offset_xy_mm" in o["place"] and "placed_offset_xy_mm" in o["place"]]
print(f"{sys.argv[1]:<27} {len(sys.argv) - 2:>5} {sum(late) / max(1, len(late)):>9.3f} {max(late, default=float('nan')):>9.3f} "
      f"{sorted(worst)[len(worst) // 2]:>12.3f} {sum(seen) / max(1, len(seen)):>9.3f} {max(seen, default=float('nan')):>10.3f}")
PY
done
echo "(c>=2: every placement from cycle 2 on, by the simulation's truth, mm; median worst: the median over the seeds of each seed's worst;"
echo " seen-true: the look after release against the truth, mm)"
