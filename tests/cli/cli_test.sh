#!/usr/bin/env bash
# The parapick command line as a user meets it: real files in a temporary directory, exit codes,
# messages and JSON. Usage: cli_test.sh PARAPICK SOURCE_DIR
set -uo pipefail
PARAPICK=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
passed=0
failed=0

# Every check's wall time, for the slowest steps printed at the end (scripts/test.sh shows them).
timings=()
check() {  # check NAME CONDITION...
  local name=$1 t0=$EPOCHREALTIME
  shift
  if "$@"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAILED: $name"
  fi
  timings+=("$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }') $name")
}

# run EXPECTED_STATUS CMD...: runs, captures stdout/stderr, checks the exit status.
run() {
  local expected=$1
  shift
  "$@" >"$TMP/out" 2>"$TMP/err"
  status=$?
  if [[ $status -ne $expected ]]; then
    echo "  '$*' exited $status, expected $expected"
    sed 's/^/  stdout: /' "$TMP/out" | head -5
    sed 's/^/  stderr: /' "$TMP/err" | head -5
    return 1
  fi
}

json() {  # json FILE PYTHON-EXPR  (the parsed document is `d`)
  /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$1"
}

has() { grep -qF -- "$2" "$1" || { echo "  '$2' not in: $(head -3 "$1")"; return 1; }; }

# The shipped cell with one frame a stop instead of three: these checks are about what the commands
# do, not how precisely they align, and three frames make every dry run three times longer to
# render (under AddressSanitizer most of all). The runs without --cell use the shipped cell itself.
CELL=$TMP/cell.yaml
grep -q "^  frames_per_look: 3 " "$SRC/config/cell.yaml" || { echo "config/cell.yaml: no 'frames_per_look: 3' to change"; exit 1; }
sed 's/^  frames_per_look: 3 /  frames_per_look: 1 /' "$SRC/config/cell.yaml" >"$CELL"
JOB=$SRC/config/jobs/demo.yaml
SCENE=$SRC/config/scenes/demo.yaml

# --help and --version
check "help" run 0 "$PARAPICK" --help
check "help lists subcommands" has "$TMP/out" "detect"
check "version" run 0 "$PARAPICK" --version
check "no subcommand is a usage error" run 2 "$PARAPICK"
check "ctl start 3x is not 3 cycles" run 2 "$PARAPICK" ctl --socket "$TMP/none.sock" start 3x
check "ctl start 3x says why" has "$TMP/err" "'3x' is not a number of cycles"
check "ctl start 0 is not a number of cycles" run 2 "$PARAPICK" ctl --socket "$TMP/none.sock" start 0

# render: image and truth
check "render demo" run 0 "$PARAPICK" render "$SCENE" --out "$TMP/frame.png" --truth "$TMP/truth.json"
check "frame written" test -s "$TMP/frame.png"
check "truth has markers with corners and pose" json "$TMP/truth.json" \
  "len(d['markers']) == 4 and all(len(m['corners_px']) == 4 and len(m['cam_T_marker']['R']) == 3 and len(m['cam_T_marker']['t_mm']) == 3 for m in d['markers'])"
check "no temporary files left" bash -c "! ls -A '$TMP' | grep -q tmp"

# detect: every marker, JSON keys, corners against the truth
for marker in square rectangle skewed keyed; do
  check "detect $marker" run 0 "$PARAPICK" detect "$TMP/frame.png" --cell "$CELL" --job "$JOB" --marker $marker --json --overlay "$TMP/overlay-$marker.png"
  cp "$TMP/out" "$TMP/$marker.json"
  check "$marker json keys" json "$TMP/$marker.json" \
    "all(k in d for k in ['found','reason','corners_px','cam_T_marker','depth_mm','errors','quality','time_ms']) and d['found'] and d['reason'] == 'none' and {'e1','e2','e3','e4','e5','e6'} <= set(d['errors'])"
  check "$marker overlay written" test -s "$TMP/overlay-$marker.png"
  check "$marker corners within 0.1 px of truth" /usr/bin/python3 - "$TMP/$marker.json" "$TMP/truth.json" $marker <<'PY'
import json, sys, math
det = json.load(open(sys.argv[1])); truth = json.load(open(sys.argv[2]))
t = next(m for m in truth['markers'] if m['name'] == sys.argv[3])['corners_px']
c = det['corners_px']
best = min(max(math.dist(c[i], t[(i + s) % 4]) for i in range(4)) for s in range(4))
sys.exit(0 if best < 0.1 else 1)
PY
done
check "human output" run 0 "$PARAPICK" detect "$TMP/frame.png" --cell "$CELL" --job "$JOB" --marker square
check "human output has errors" has "$TMP/out" "e1 "

# Not in view: exit 1, found false with a reason
cat >"$TMP/empty.yaml" <<YAML
markers_from: $SRC/config/jobs/demo.yaml
camera: {image_size_px: [720, 1280], intrinsics: {ku: 985.03, kv: 984.62, u0: 378.33, v0: 619.76}}
camera_pose: {look_from_mm: [0, 0, 300], look_at_mm: [0, 0, 0]}
effects: {noise_sigma: 2, blur_sigma_px: 0.7}
objects: []
YAML
sed -i "s|markers_from: $SRC/config/jobs/demo.yaml|markers_from: $(realpath --relative-to="$TMP" "$JOB")|" "$TMP/empty.yaml"
check "render empty scene" run 0 "$PARAPICK" render "$TMP/empty.yaml" --out "$TMP/empty.png"
check "no marker: exit 1" run 1 "$PARAPICK" detect "$TMP/empty.png" --cell "$CELL" --job "$JOB" --marker square --json
check "no marker: found false with reason" json "$TMP/out" "d['found'] is False and d['reason'] == 'no_marker' and d['corners_px'] is None"

# Bad input: exit 2 and one clear line naming the file
check "missing frame" run 2 "$PARAPICK" detect "$TMP/nope.png" --cell "$CELL" --job "$JOB" --marker square
check "missing frame named" has "$TMP/err" "$TMP/nope.png: no such file"
echo "not an image" >"$TMP/text.png"
check "non-image" run 2 "$PARAPICK" detect "$TMP/text.png" --cell "$CELL" --job "$JOB" --marker square
check "non-image named" has "$TMP/err" "$TMP/text.png: not an image"
check "directory as frame" run 2 "$PARAPICK" detect "$TMP" --cell "$CELL" --job "$JOB" --marker square
touch "$TMP/unreadable.png" && chmod 000 "$TMP/unreadable.png"
if [[ $(id -u) -ne 0 ]]; then
  check "unreadable" run 2 "$PARAPICK" detect "$TMP/unreadable.png" --cell "$CELL" --job "$JOB" --marker square
fi
check "unknown marker" run 2 "$PARAPICK" detect "$TMP/frame.png" --cell "$CELL" --job "$JOB" --marker circle
check "unknown marker lists known ones" has "$TMP/err" "known are square, rectangle, skewed, keyed"

cat >"$TMP/bad-shape.yaml" <<'YAML'
markers:
  - name: square
    corners_mm: [[-30, -30], [30, -30], [34, 30], [-30, 30]]
    appearance: dark_on_light
YAML
check "not a parallelogram" run 2 "$PARAPICK" detect "$TMP/frame.png" --cell "$CELL" --job "$TMP/bad-shape.yaml" --marker square
check "not a parallelogram: file:line:col and key" has "$TMP/err" "$TMP/bad-shape.yaml:3:17: markers[0].corners_mm:"
check "not a parallelogram: value" has "$TMP/err" "x1-x2+x3-x4 = 4 mm"
check "one line" test "$(wc -l <"$TMP/err")" -eq 1

cat >"$TMP/bad-size.yaml" <<'YAML'
markers:
  - name: square
    size_mm: {width: -60, height: 60}
    appearance: dark_on_light
YAML
check "negative size" run 2 "$PARAPICK" detect "$TMP/frame.png" --cell "$CELL" --job "$TMP/bad-size.yaml" --marker square
check "negative size named" has "$TMP/err" "bad-size.yaml:3:22: markers[0].size_mm.width: -60 is not allowed: must be > 0 mm"

cat >"$TMP/bad-colour.yaml" <<'YAML'
markers:
  - name: square
    size_mm: {width: 60, height: 60}
    appearance: {colour: {hue_deg: [10, 10], saturation: [0.5, 1]}}
YAML
check "empty colour range" run 2 "$PARAPICK" detect "$TMP/frame.png" --cell "$CELL" --job "$TMP/bad-colour.yaml" --marker square
check "empty colour range named" has "$TMP/err" "markers[0].appearance.colour.hue_deg: [10, 10] is an empty range"

check "missing cell file" run 2 "$PARAPICK" detect "$TMP/frame.png" --cell "$TMP/none.yaml" --job "$JOB" --marker square
check "missing cell file named" has "$TMP/err" "$TMP/none.yaml: cannot open"

sed 's/image_size_px: \[720, 1280\]/image_size_px: [640, 480]/; s/u0: 378.33, v0: 619.76/u0: 320, v0: 240/' "$TMP/empty.yaml" >"$TMP/small.yaml"
check "render small" run 0 "$PARAPICK" render "$TMP/small.yaml" --out "$TMP/small.png"
check "frame of the wrong size" run 2 "$PARAPICK" detect "$TMP/small.png" --cell "$CELL" --job "$JOB" --marker square
check "wrong size named" has "$TMP/err" "640x480 px does not match camera.image_size_px [720, 1280]"

check "overlay into a missing directory" run 2 "$PARAPICK" detect "$TMP/frame.png" --cell "$CELL" --job "$JOB" --marker square --overlay "$TMP/no/such/dir/o.png"
mkdir -p "$TMP/cfg/scenes" "$TMP/cfg/jobs" && cp "$JOB" "$TMP/cfg/jobs/"
sed 's/noise_sigma: 2.0/noise_sigma: -1/' "$SCENE" >"$TMP/cfg/scenes/demo.yaml"
check "render scene with a bad key" run 2 "$PARAPICK" render "$TMP/cfg/scenes/demo.yaml" --out "$TMP/x.png"
check "bad scene key named" has "$TMP/err" "effects.noise_sigma: -1 is not allowed: 0 to 64 grey levels"
check "no image after a failed render" test ! -e "$TMP/x.png"


# run --dry-run: the demo job against the simulated cell
check "run demo" run 0 "$PARAPICK" run "$JOB" --cell "$CELL" --dry-run --summary-json "$TMP/summary.json" --log-dir "$TMP/logs"
check "run prints a result per operation" has "$TMP/out" "3 of 3 operations succeeded"
# A cell file from before the learned first move was fitted (strategy.learn.rate) still runs, and
# says the setting is ignored.
sed 's/  learn: {enabled: true, window: 8,/  learn: {enabled: true, rate: 0.5,/' "$CELL" >"$TMP/former-cell.yaml"
check "a former learn.rate is in the edited cell" grep -q "learn: {enabled: true, rate: 0.5," "$TMP/former-cell.yaml"
check "run with a former setting" run 0 "$PARAPICK" run "$JOB" --cell "$TMP/former-cell.yaml" --dry-run
check "the former setting is named as ignored" has "$TMP/err" "former-cell.yaml:"
check "the former setting's key and what to do" has "$TMP/err" "strategy.learn.rate: ignored: 'rate' is no longer a setting"
check "summary keys" json "$TMP/summary.json" \
  "len(d['operations']) == 3 and d['totals']['succeeded'] == 3 and all(o['outcome'] == 'ok' and all(k in o for k in ['part','target','duration_s','pick','place']) and all(k in o[p] for p in ['pick','place'] for k in ['moves_coarse','moves_fine','moves_translate','moves_rotate','lateral_mm','depth_mm','tilt_deg','yaw_deg']) and 'placed_error_mm' in o['place'] and 'placed_yaw_deg' in o['place'] for o in d['operations'])"
check "event log written" bash -c "ls '$TMP'/logs/events-*.jsonl >/dev/null"
check "event log is versioned JSON lines" /usr/bin/python3 -c "
import json, glob, sys
lines = [json.loads(l) for f in glob.glob(sys.argv[1] + '/events-*.jsonl') for l in open(f)]
ok = lines and all(e['schema'] == 'parapick.events/1' for e in lines) and lines[0]['kind'] == 'job_start' and lines[-1]['kind'] == 'job_end'
ok = ok and sum(e['kind'] == 'aligned' for e in lines) == 6
sys.exit(0 if ok else 1)" "$TMP/logs"
# Several cycles in a dry run: the cell is restocked between them (a new scatter of parts, the placed
# ones taken off the targets), as `serve` does; from cycle 2 on every part was once not found.
sed 's/^cycles: 1$/cycles: 4/' "$JOB" >"$TMP/four-cycles.yaml"
check "the four-cycle job differs" bash -c "! cmp -s '$JOB' '$TMP/four-cycles.yaml'"
check "run four cycles" run 0 "$PARAPICK" run "$TMP/four-cycles.yaml" --cell "$CELL" --dry-run --summary-json "$TMP/four.json" \
  --log-dir "$TMP/four-logs"
check "four cycles: every operation succeeded" has "$TMP/out" "12 of 12 operations succeeded"
check "four cycles: the summary has all twelve" json "$TMP/four.json" \
  "len(d['operations']) == 12 and all(o['outcome'] == 'ok' for o in d['operations']) and {o['cycle'] for o in d['operations']} == {0, 1, 2, 3}"
# The first look (from the look pose) at each cycle's first part sees it somewhere else: a new
# scatter, not cycle 0's again.
check "four cycles: a new scatter each cycle" /usr/bin/python3 -c "
import json, glob, sys
lines = [json.loads(l) for f in sorted(glob.glob(sys.argv[1] + '/events-*.jsonl')) for l in open(f)]
first = {}
for e in lines:
    if e['kind'] == 'look' and e.get('phase') == 'pick' and e.get('operation') == 0 and 'corners_px' in e:
        first.setdefault(e['cycle'], tuple(round(v, 1) for p in e['corners_px'] for v in p))
sys.exit(0 if sorted(first) == [0, 1, 2, 3] and len(set(first.values())) == 4 else 1)" "$TMP/four-logs"
# The paper releases as if the marker were at its goal, and lands 0.4-0.7 mm off: over the shipped
# placement tolerance, so give the paper's own figures (1.2 mm, 1 degree) for this check.
sed 's/^  tolerance: {mm: 0.3, deg: 0.5}/  tolerance: {mm: 1.2, deg: 1.0}/' "$CELL" >"$TMP/paper-cell.yaml"
grep -q "tolerance: {mm: 1.2, deg: 1.0}" "$TMP/paper-cell.yaml" || { echo "config/cell.yaml: no placement tolerance to change"; exit 1; }
check "strategy override" run 0 "$PARAPICK" run "$SRC/config/scenarios/paper-exp1.yaml" --cell "$TMP/paper-cell.yaml" --dry-run --strategy paper --seed 7 --summary-json "$TMP/p1.json"
check "strategy and seed in the summary" json "$TMP/p1.json" "d['totals']['strategy'] == 'paper' and d['totals']['seed'] == 7"
check "bad strategy is a usage error" run 2 "$PARAPICK" run "$JOB" --cell "$CELL" --dry-run --strategy slow
check "no --dry-run with the fake robot: refused" run 2 "$PARAPICK" run "$JOB" --cell "$CELL"
check "refusal explains" has "$TMP/err" "robot.driver: fake is the simulated cell: add --dry-run"
check "a dry run takes no --camera" run 2 "$PARAPICK" run "$JOB" --cell "$CELL" --dry-run --camera /dev/video0
mkdir -p "$TMP/shots" && cp "$TMP/frame.png" "$TMP/shots/a.png" && cp "$TMP/frame.png" "$TMP/shots/b.png"
check "detect on every recorded frame" run 0 "$PARAPICK" detect "images:$TMP/shots" --cell "$CELL" --job "$JOB" --marker square --json
check "one JSON object per frame" test "$(grep -c '"found":true' "$TMP/out")" -eq 2
check "detect on a missing folder" run 2 "$PARAPICK" detect "images:$TMP/none" --cell "$CELL" --job "$JOB" --marker square
check "missing folder named" has "$TMP/err" "images:$TMP/none: no such directory"

# Record and replay.
check "run --record" run 0 "$PARAPICK" run --record "$TMP/rec"
check "recording has frames" test -s "$TMP/rec/frames/000001.png" -a -s "$TMP/rec/interactions.jsonl" -a -s "$TMP/rec/events.jsonl"
check "replay: identical" run 0 "$PARAPICK" replay "$TMP/rec" --json
check "replay JSON" json "$TMP/out" "d['identical'] and d['differences'] == 0 and d['events_same'] == d['events_recorded'] > 20"
sed 's/^  lateral_tol_mm: 0.08$/  lateral_tol_mm: 0.01/' "$TMP/rec/cell.yaml" >"$TMP/tight.yaml"
check "replay with other settings: differences" run 1 "$PARAPICK" replay "$TMP/rec" --cell "$TMP/tight.yaml"
# Where depends on how the tighter tolerance first tells: an event that differs (an alignment that
# now goes on), or an interaction today's code makes that the recording did not (more frames at a
# stop near the tolerance, strategy.frames_near_tolerance).
check "replay says where" grep -qE '^recorded: \{"schema":"parapick.events/1","t_s":0,"kind":"aligned"|^stopped( before any event differed)?: at interaction [0-9]+: today.s code asks for ' "$TMP/out"
# A replay that departs before any event differs has not passed: it never says "0 differences".
check "replay never reports 0 differences" bash -c "! grep -q '^0 differences' '$TMP/out'"
check "replay of a non-recording" run 2 "$PARAPICK" replay "$TMP"
check "non-recording named" has "$TMP/err" "is this a recording directory"
check "record never overwrites" run 2 "$PARAPICK" run --record "$TMP/rec"
check "overwrite refused, explained" has "$TMP/err" "already holds a recording"

check "embedded demo: run with no job" run 0 "$PARAPICK" run --summary-json "$TMP/embedded.json"
check "embedded demo summary" json "$TMP/embedded.json" "d['totals']['succeeded'] == 3"
check "job without --cell" run 2 "$PARAPICK" run "$JOB" --dry-run
check "job without --cell explained" has "$TMP/err" "--cell CELL.yaml is required with a job file"

# A failed operation: exit 1, the outcome named in the summary
sed 's/look: {height_mm: 260}, goal: {depth_mm: 200}, grasp: {xyz_mm: \[0, 0, 5\]}, approach_mm: 60}/look: {tool_pose: {xyz_mm: [700, -420, 300], abc_deg: [180, 0, 0]}}, approach_mm: 60}/' "$JOB" >"$TMP/cfg/jobs/lost.yaml"
check "job with an unreachable marker" run 1 "$PARAPICK" run "$TMP/cfg/jobs/lost.yaml" --cell "$CELL" --dry-run --summary-json "$TMP/lost.json"
check "failure named in the summary" json "$TMP/lost.json" "d['totals']['failed'] >= 1 and d['operations'][0]['outcome'] == 'marker_not_found' and d['totals']['failures_by_reason'].get('marker_not_found', 0) >= 1"

# Bad job and cell files: exit 2, nothing run, no summary written
cat >"$TMP/bad-job.yaml" <<'YAML'
markers:
  - {name: m, size_mm: {width: 50, height: 50}, appearance: dark_on_light}
parts:
  - {name: p, marker: m, at: {xyz_mm: [400, 0, 20], abc_deg: [180, 0, 0]}}
targets:
  - {name: t, marker: m, at: {xyz_mm: [400, 200, 0], abc_deg: [180, 0, 0]}}
sequence:
  - {part: p, target: nowhere}
YAML
check "unknown target in the sequence" run 2 "$PARAPICK" run "$TMP/bad-job.yaml" --cell "$CELL" --dry-run --summary-json "$TMP/never.json"
check "unknown target named" has "$TMP/err" "bad-job.yaml:8:23: sequence[0].target: 'nowhere' is not a target of this job: known are t"
check "no summary after bad input" test ! -e "$TMP/never.json"
sed 's/  name: fast /  name: quick /' "$CELL" >"$TMP/bad-cell.yaml"
check "unknown strategy in the cell file" run 2 "$PARAPICK" run "$JOB" --cell "$TMP/bad-cell.yaml" --dry-run
check "unknown strategy named" has "$TMP/err" "strategy.name: 'quick' is not allowed: paper (as published) or fast (ours)"
sed 's/  workspace_mm: {min: \[150, -450, -10\], max: \[750, 450, 700\]}/  workspace_mm: {min: [150, -450, 800], max: [750, 450, 700]}/' "$CELL" >"$TMP/bad-box.yaml"
check "inverted workspace box" run 2 "$PARAPICK" run "$JOB" --cell "$TMP/bad-box.yaml" --dry-run
check "inverted workspace box named" has "$TMP/err" "limits.workspace_mm: min must be below max"

# Calibration: hand-eye samples collected in the simulated cell, the camera from the same images,
# results written into a copy of the cell file with every other line kept.
check "hand-eye collect (dry run)" run 0 "$PARAPICK" calibrate hand-eye --cell "$CELL" --board chessboard:9x6:20 \
  --collect "$SRC/config/calibration/hand-eye-poses.yaml" --out "$TMP/he" --dry-run --json
cp "$TMP/out" "$TMP/he.json"
check "hand-eye images and samples written" test -s "$TMP/he/011.png" -a -s "$TMP/he/samples.yaml"
check "hand-eye JSON" json "$TMP/he.json" "len(d['solutions']) == 5 and len(d['samples']) == 12 and 'xyz_mm' in d['tool_T_cam']"
check "hand-eye within the arm's own error of the truth" json "$TMP/he.json" "d['sim_truth_error_mm'] < 5 and d['sim_truth_error_deg'] < 1"
cp "$CELL" "$TMP/cal-cell.yaml"
check "hand-eye from samples, written" run 0 "$PARAPICK" calibrate hand-eye --cell "$TMP/cal-cell.yaml" --board chessboard:9x6:20 \
  --samples "$TMP/he/samples.yaml" --write
check "hand-eye written line" grep -q "^  tool_T_cam: {xyz_mm: \[100\.0" "$TMP/cal-cell.yaml"
check "hand-eye kept the comments" grep -q "^  # The camera in the tool frame, from hand-eye calibration" "$TMP/cal-cell.yaml"
# Configured as linear, so that writing the estimate shows (the images came from the sRGB cell).
sed -i 's/^  response: srgb /  response: linear /' "$TMP/cal-cell.yaml"
check "the cell to calibrate says linear" grep -q "^  response: linear " "$TMP/cal-cell.yaml"
check "camera calibration" run 0 "$PARAPICK" calibrate camera --board chessboard:9x6:20 "$TMP"/he/0*.png --json --write "$TMP/cal-cell.yaml"
cp "$TMP/out" "$TMP/cam.json"
check "camera JSON" json "$TMP/cam.json" "abs(d['ku'] - 985.03) < 5 and abs(d['u0'] - 378.33) < 3 and len(d['distortion']) == 5 and d['rms_px'] < 0.2"
check "camera coverage warned" json "$TMP/cam.json" "any('of the image' in w for w in d['warnings'])"
check "camera written" grep -q "^  intrinsics: {ku: 98[45]\." "$TMP/cal-cell.yaml"
# The simulated cell's true camera is sRGB (the shipped default): the estimate from the board's edges.
check "camera JSON: the response, estimated" json "$TMP/cam.json" \
  "d['response'] == 'srgb' and abs(d['response_fit']['gamma'] - 2.24) < 0.15 and d['response_fit']['edges'] > 100"
check "camera written: the response, its comment kept" grep -q "^  response: srgb   # tone curve" "$TMP/cal-cell.yaml"
check "the written cell file still loads" run 0 "$PARAPICK" run "$JOB" --cell "$TMP/cal-cell.yaml" --dry-run
check "camera: bad board" run 2 "$PARAPICK" calibrate camera --board chessboard:9x6 "$TMP"/he/000.png
check "camera: bad board explained" has "$TMP/err" "'chessboard:9x6' is not allowed: chessboard:COLSxROWS:SQUARE_MM"
check "camera: board not in the images" run 1 "$PARAPICK" calibrate camera --board chessboard:7x5:20 "$TMP"/he/00[0-3].png
check "camera: not found explained" has "$TMP/err" "the board chessboard:7x5:20 was found in 0 of 4 images"
check "camera: bad charuco board" run 2 "$PARAPICK" calibrate camera --board charuco:5x7:30:40 "$TMP"/he/000.png
check "camera: bad charuco explained" has "$TMP/err" "the marker smaller than the square"
check "hand-eye collect on the fake robot needs --dry-run" run 2 "$PARAPICK" calibrate hand-eye --cell "$CELL" --board chessboard:9x6:20 \
  --collect "$SRC/config/calibration/hand-eye-poses.yaml" --out "$TMP/he3"
check "hand-eye collect refusal explained" has "$TMP/err" "robot.driver: fake is the simulated cell: add --dry-run"

# parapick check: store the reference observation, check it, then knock the simulated camera.
cp "$CELL" "$TMP/check.yaml"
check "check before --store" run 1 "$PARAPICK" check --cell "$TMP/check.yaml" --dry-run
check "check says to store" has "$TMP/out" "no stored observation yet"
check "check --store" run 0 "$PARAPICK" check --cell "$TMP/check.yaml" --dry-run --store
check "stored in the cell file" grep -q "^  expected_cam_T_marker: {R: \[\[" "$TMP/check.yaml"
check "check holds" run 0 "$PARAPICK" check --cell "$TMP/check.yaml" --dry-run --json
check "check JSON" json "$TMP/out" "d['within_tolerance'] and d['off_mm'] < 0.3"
sed -i 's/  hand_eye_error: {xyz_mm: \[0.6, -0.5, 0.6\]/  hand_eye_error: {xyz_mm: [1.6, -0.5, 0.6]/' "$TMP/check.yaml"
check "a knocked camera is a drift" run 1 "$PARAPICK" check --cell "$TMP/check.yaml" --dry-run
check "drift explained" grep -qE "calibration has drifted: the reference marker is (0\.9[5-9]|1\.0[0-5])[0-9]* mm" "$TMP/out"
grep -v "^  reference_marker_at" "$TMP/check.yaml" >"$TMP/check-nosim.yaml"
check "check needs the simulated marker in a dry run" run 2 "$PARAPICK" check --cell "$TMP/check-nosim.yaml" --dry-run
awk '/^check:/ {skip = 1; next} /^[a-z]/ {skip = 0} !skip' "$CELL" >"$TMP/no-check.yaml"
check "check without a section" run 2 "$PARAPICK" check --cell "$TMP/no-check.yaml" --dry-run
check "missing section named" has "$TMP/err" "no check: section"

total=$(printf '%s\n' "${timings[@]}" | awk '{ s += $1 } END { printf "%.1f", s }')
echo "cli: $total s in all; the slowest steps (seconds): $(printf '%s\n' "${timings[@]}" | sort -rn | head -6 | paste -sd ';' | sed 's/;/; /g')"
echo "cli: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
