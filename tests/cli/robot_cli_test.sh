#!/usr/bin/env bash
# The HIWIN tools as an integrator meets them: parapick-fake-hiwin as a real process on loopback,
# `parapick robot ...` and a dry run through the HIWIN driver against it.
# Usage: robot_cli_test.sh PARAPICK PARAPICK_FAKE_HIWIN SOURCE_DIR
set -uo pipefail
PARAPICK=$1
FAKE=$2
SRC=$3
TMP=$(mktemp -d)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT
passed=0
failed=0

check() {
  local name=$1
  shift
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $name"; fi
}
run() {
  local expected=$1
  shift
  timeout 60 "$@" >"$TMP/out" 2>"$TMP/err"
  status=$?
  if [[ $status -ne $expected ]]; then
    echo "  '$*' exited $status, expected $expected"
    sed 's/^/  stdout: /' "$TMP/out" | head -5
    sed 's/^/  stderr: /' "$TMP/err" | head -5
    return 1
  fi
}
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$1"; }
has() { grep -qF -- "$2" "$1" || { echo "  '$2' not in: $(head -3 "$1")"; return 1; }; }

# start_fake NAME ARGS...: starts the fake on a free port; sets FAKE_PORT.
start_fake() {
  local name=$1
  shift
  "$FAKE" --port 0 "$@" >"$TMP/$name.log" 2>&1 &
  PIDS+=($!)
  for _ in $(seq 100); do
    FAKE_PORT=$(sed -n 's/^parapick-fake-hiwin: serving on 127.0.0.1:\([0-9]*\)$/\1/p' "$TMP/$name.log")
    [[ -n $FAKE_PORT ]] && return 0
    sleep 0.05
  done
  echo "  the fake controller did not start: $(cat "$TMP/$name.log")"
  return 1
}

CELL=$SRC/config/cell.fake-hiwin.yaml
JOB=$SRC/config/jobs/demo.yaml

check "fake --help" run 0 "$FAKE" --help
check "fake --help names faults" has "$TMP/out" "--drop-after-motion-ms"
check "fake bad exception spec" run 2 "$FAKE" --port 0 --exception nonsense
check "fake bad exception named" has "$TMP/err" "expected FC:ADDRESS:CODE"

start_fake main --time-scale 0.05
P=$FAKE_PORT
check "status --json" run 0 "$PARAPICK" robot status --cell "$CELL" --port "$P" --json
cp "$TMP/out" "$TMP/status.json"
check "status pose" json "$TMP/status.json" "d['pose']['x_mm'] == 450 and d['pose']['a_deg'] == 180 and set(d['pose']) >= {'x_mm','y_mm','z_mm','a_deg','b_deg','c_deg'}"
check "status joints and state" json "$TMP/status.json" "len(d['joints_deg']) == 6 and d['motion_state'] == 1 and d['link_latency_ms'] > 0"
check "status says what is unsupported" json "$TMP/status.json" "d['servo'] == 'not supported by this register map'"
check "status text" run 0 "$PARAPICK" robot status --cell "$CELL" --port "$P"
check "status text motion" has "$TMP/out" "motion       1 (idle)"

check "move without --yes is refused" run 2 "$PARAPICK" robot move --cell "$CELL" --port "$P" --to 500,20,350,180,0,45
check "move without --yes says why" has "$TMP/err" "repeat with --yes"
check "move outside the box is refused" run 2 "$PARAPICK" robot move --cell "$CELL" --port "$P" --to 900,0,350,180,0,0 --yes
check "move outside the box says so" has "$TMP/err" "outside the workspace box"
check "nothing moved yet" run 0 "$PARAPICK" robot status --cell "$CELL" --port "$P" --json
check "pose unchanged" json "$TMP/out" "d['pose']['x_mm'] == 450"
check "move --to needs six values" run 2 "$PARAPICK" robot move --cell "$CELL" --port "$P" --to 500,20,350 --yes
check "move --yes" run 0 "$PARAPICK" robot move --cell "$CELL" --port "$P" --to 500,20,350,180,0,45 --yes --json
check "move reached" json "$TMP/out" "d['moved'] and abs(d['pose']['x_mm'] - 500) < 1e-9 and abs(d['pose']['c_deg'] - 45) < 1e-9"
check "gripper close" run 0 "$PARAPICK" robot gripper close --cell "$CELL" --port "$P"
check "gripper close says DO1 on" has "$TMP/out" "gripper closed (DO1 on)"
check "gripper open" run 0 "$PARAPICK" robot gripper open --cell "$CELL" --port "$P"
check "gripper bad state" run 2 "$PARAPICK" robot gripper half --cell "$CELL" --port "$P"
check "stop" run 0 "$PARAPICK" robot stop --cell "$CELL" --port "$P"
check "stop reported" has "$TMP/out" "STOP sent; motion state 1 (idle)"

# A busy arm: status and stop work, a move is refused.
start_fake busy --busy
B=$FAKE_PORT
check "busy status" run 0 "$PARAPICK" robot status --cell "$CELL" --port "$B" --json
check "busy state" json "$TMP/out" "d['motion_state'] == 2 and not d['idle']"
check "busy arm: move refused" run 3 "$PARAPICK" robot move --cell "$CELL" --port "$B" --to 500,0,350,180,0,0 --yes
check "busy arm: reason" has "$TMP/err" "not idle at connect (motion state 2: running)"
check "busy arm: stop" run 0 "$PARAPICK" robot stop --cell "$CELL" --port "$B"
check "after stop: idle" run 0 "$PARAPICK" robot status --cell "$CELL" --port "$B" --json
check "after stop: state 1" json "$TMP/out" "d['motion_state'] == 1"

# A link lost mid-move.
start_fake drop --time-scale 1 --drop-after-motion-ms 100
D=$FAKE_PORT
check "drop mid-move" run 3 "$PARAPICK" robot move --cell "$CELL" --port "$D" --to 450,0,150,180,0,0 --yes
check "drop mid-move reported" has "$TMP/err" "link to the controller lost"

# No controller at all.
check "no controller" run 3 "$PARAPICK" robot status --cell "$CELL" --port 1
check "no controller named" has "$TMP/err" "cannot connect to the controller at 127.0.0.1:1"

# A bad register map is rejected with file:line before anything connects.
sed 's/  word_order: low_first/  word_order: middle_first/' "$CELL" >"$TMP/bad-order.yaml"
check "bad word order" run 2 "$PARAPICK" robot status --cell "$TMP/bad-order.yaml" --port "$P"
check "bad word order named" has "$TMP/err" "bad-order.yaml:"
check "bad word order key" has "$TMP/err" "hiwin.word_order: 'middle_first' is not allowed: low_first (HIWIN community code) or high_first"
sed 's/pose_ir: 400/pose_ir: 305/' "$CELL" >"$TMP/overlap.yaml"
check "overlapping registers" run 2 "$PARAPICK" robot status --cell "$TMP/overlap.yaml" --port "$P"
check "overlapping registers named" has "$TMP/err" "pose_ir (305..316) overlaps joints_ir (300..311)"

# The demo job, dry run, through the HIWIN driver against the fake.
start_fake demo --time-scale 0
sed "s/  port: 15020 /  port: $FAKE_PORT /" "$CELL" >"$TMP/cell-demo.yaml"
check "demo through the HIWIN driver" run 0 "$PARAPICK" run "$JOB" --cell "$TMP/cell-demo.yaml" --dry-run --summary-json "$TMP/summary.json"
check "demo: 3 of 3" has "$TMP/out" "3 of 3 operations succeeded"
check "demo summary" json "$TMP/summary.json" "d['totals']['succeeded'] == 3"
check "real run: a missing camera is named before anything moves" run 3 "$PARAPICK" run "$JOB" --cell "$TMP/cell-demo.yaml" \
  --camera /dev/video-parapick-missing
check "real run: camera error" has "$TMP/err" "camera: /dev/video-parapick-missing: no such device"
sed 's/  host: 127.0.0.1 /  host: 192.168.0.1 /' "$CELL" >"$TMP/real-host.yaml"
check "dry run never talks to a real controller" run 2 "$PARAPICK" run "$JOB" --cell "$TMP/real-host.yaml" --dry-run
check "dry run real host explained" has "$TMP/err" "only to a fake controller on a loopback address"
# Loopback by address, before any name is resolved: names that only start like one are refused.
for host in 127.example.invalid 127.0.0.1.example.com localhost.example ::2 0x7f000001; do
  sed "s/  host: 127.0.0.1 /  host: \"$host\" /" "$CELL" >"$TMP/host.yaml"
  check "dry run refuses host $host" run 2 "$PARAPICK" run "$JOB" --cell "$TMP/host.yaml" --dry-run
  check "dry run host $host explained" has "$TMP/err" "only to a fake controller on a loopback address"
done

echo "robot cli: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
