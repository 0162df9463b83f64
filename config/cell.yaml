# parapick cell file: how this cell is configured.
# Units are in every key's name: mm, px, degrees (YAML only), seconds. Poses are
# {xyz_mm: [x, y, z], abc_deg: [A, B, C]} with HIWIN's R = Rz(C) Ry(B) Rx(A).

# cell_name: cell-07          # in every logged event and in `review --by-cell`; default: the host name

camera:
  # The configured (calibrated) model; the defaults are the paper's Table 1 (720 x 1280 portrait).
  image_size_px: [720, 1280]          # width, height
  intrinsics: {ku: 985.03, kv: 984.62, gamma: 0.0, u0: 378.33, v0: 619.76}
  distortion: [-0.06, 0.09, 0.0, 0.0, 0.0]   # OpenCV order: k1 k2 p1 p2 [k3 [k4 k5 k6]]
  response: srgb                      # tone curve of the frames: linear, srgb or {gamma: G}

capture:
  # The flange webcam on the real cell (dry runs render their frames). Every setting is read back
  # from the device; one it ignores is logged by name. images:DIR or video:FILE replay recordings.
  source: /dev/video0       # better: /dev/v4l/by-id/usb-..., stable when replugged
  size_px: [1280, 720]      # what the device delivers
  rotate_deg: 90            # clockwise, to camera.image_size_px (portrait, as in the paper)
  fps: 30
  pixel_format: MJPG        # MJPG or YUYV
  # exposure: 156           # fix these on a real cell: auto exposure, white balance and focus
  # white_balance_k: 4600   # otherwise change the image between looks
  # focus: 0
  latency_s: 0.1            # a frame delivered at t counts as exposed at t - 0.1 s

detector:
  method: subpixel          # paper: the paper's contour vertices (to reproduce it; ~1.5 px of error)
  decimation: 4             # coarse search on every 4th pixel
  min_area_px2: 600         # smaller blobs are reported as too_small
  max_shape_residual: 0.1   # how far the quadrilateral may be from a rigid view of the marker
  max_line_rms_px: 0.6      # how straight each side must be
  max_reprojection_px: 0.2  # a frame whose corners are further (RMS) from a view of the marker is left out
  min_solidity: 0.9         # blob area / convex hull area (lower: partly hidden)
  min_contrast: 20          # grey levels between marker and background
  border_margin_px: 2       # corners nearer the border than this: touching_border
  ambiguity_margin_px: 10   # two candidates this close in distance from the centre: ambiguous
  edge_half_window_px: 0    # sub-pixel edge profile half-length in px; 0 = measure the blur per side
  edge_channel: luma        # luma: MJPG and YUYV (their chroma is at half resolution); colour: full-resolution chroma only

hand_eye:
  # The camera in the tool frame, from hand-eye calibration. The paper assumes no rotation.
  # 100 mm off the tool axis keeps a held part (up to ~80 mm across) out of the view.
  tool_T_cam: {xyz_mm: [100, 0, -110], abc_deg: [0, 0, 0]}

robot:
  driver: fake              # fake: the simulated cell (--dry-run); hiwin: the hiwin: section (config/cell.fake-hiwin.yaml)
  move_timeout_s: 30
  gripper_timeout_s: 3
  settle_s: 0.15            # wait after a move before a frame counts
  home: {xyz_mm: [450, 0, 400], abc_deg: [180, 0, 0]}

strategy:
  name: fast                # paper: exactly as published; fast: ours (see bench/RESULTS.md)
  # paper
  epsilon_px: 4             # Step 2.1 threshold on e1, e2
  delta_px: 2               # Step 2.2 threshold on e3, e4
  # Table 2. units: mm_per_px (K1 e1 mm) or depth_normalised (K1 a fraction: K1 e1 Z/ku mm, Z from
  # eq. 3); the paper gives no units for K1-K4, so both are readings of it (bench/RESULTS.md, Section 4)
  gains: {units: mm_per_px, k1_mm_per_px: 0.2463, k2_mm_per_px: 0.2463, k_deg_per_px: 0.3175, k5: 1, k6: 1}
  # fast: stop when the measured residual is within these (above the arm's repeatability, below the targets)
  lateral_tol_mm: 0.08
  depth_tol_mm: 0.15
  angle_tol_deg: 0.08
  # fast: learn how each station's first move errs (the arm's error where the tool goes, the
  # hand-eye error) from the look after it, fitted to the commanded move over the last `window`
  # alignments, and command the corrected move; the look pose's tilt is averaged with the station's
  # earlier looks. Kept in the daemon's state directory (corrections.json). From the fourth cycle
  # most alignments take one move (bench/RESULTS.md, "Learned first-move correction")
  learn: {enabled: true, window: 8, max_residual_mm: 3, max_residual_deg: 1.5}
  frames_per_look: 3        # frames averaged at each stop (MJPG corners are noisier; bench/RESULTS.md)
  # fast: a stop whose measured residual is just outside the tolerances (within 3 times them) takes
  # more frames, this many in all, and decides on their average rather than moving on one look's
  # noise; 0: never (bench/RESULTS.md, "Alignment")
  frames_near_tolerance: 12
  detection_attempts: 3     # new frames before "not found" at one stop
  max_moves: 20             # per alignment, coarse included

limits:
  workspace_mm: {min: [150, -450, -10], max: [750, 450, 700]}   # tool position box, base frame
  coarse_step: {mm: 500, deg: 90}   # largest coarse move
  fine_step: {mm: 40, deg: 15}      # largest fine move
  transfer_step: {mm: 1200, deg: 180}   # largest move to a configured pose (look pose, home)
  frame_timeout_s: 2

service:                    # what parapick serve may do by itself
  resume_after_crash: operator   # operator: after any restart nothing moves until `parapick ctl start`;
                                 # automatic: resume after a crash while running (healthy, nothing held)

placement:
  equal_view: true           # align to a target from the view that saw the part at its pick: the hand-eye
                             # calibration's rotation error then cancels between pick and place
  verify: true               # after release, look again from the pose that aligned to the target: the part's
                             # marker against where it belongs (placed_off beyond the tolerance, part_lost unseen)
  tolerance: {mm: 0.3, deg: 0.5}   # in the target's plane, and about its normal
  learn: true                # feed the measured offsets forward into the next release at that target

recovery:                   # retry (the alignment, from the look pose), skip (the operation) or stop (the job)
  marker_not_found: {action: retry, attempts: 2}
  ambiguous: {action: skip}
  marker_left_image: {action: retry, attempts: 1}
  not_converged: {action: retry, attempts: 1}
  step_too_large: {action: skip}
  outside_workspace: {action: skip}
  robot_fault: {action: stop}
  camera_fault: {action: stop}
  link_lost: {action: stop}
  part_not_gripped: {action: stop}
  placed_off: {action: retry, attempts: 1}   # retry: pick it up from where it lies and place it again
  part_lost: {action: stop}                  # not seen where it was released: always stop (it may be in the gripper)

logging:                    # the event log and failure snapshots (README, "Event log"); written where
  # `--log-dir` says (serve: /var/log/parapick), or to dir: when set here.
  per: day                  # day: events-YYYY-MM-DD.jsonl; shift: events-YYYY-MM-DD-HHMM.jsonl
  shift_starts: ["06:00", "14:00", "22:00"]
  max_total_mb: 1000        # all event logs together; the oldest go first
  snapshots: {max_files: 200, max_total_mb: 200, last_events: 50}

check:
  # parapick check: a reference marker fixed in the cell, viewed from a stored tool pose. After
  # calibrating, `parapick check --cell ... --store` records where the camera sees it; later runs
  # compare. Tolerances a little above the pose estimate's repeatability.
  marker: {name: reference, size_mm: {width: 40, height: 40}, appearance: dark_on_light, symmetry_deg: 90}
  view_pose: {xyz_mm: [650, 0, 140], abc_deg: [180, 0, 0]}   # the camera 250 mm above it
  tolerance: {mm: 0.3, deg: 0.2}

sim:
  # The simulated cell behind --dry-run: how the real cell differs from the configuration above.
  hand_eye_error: {xyz_mm: [0.6, -0.5, 0.6], abc_deg: [0.3, -0.3, 0.25]}   # about 1 mm and 0.5 degrees
  kinematic_error: {scale: 0.005, rotation_deg_per_m: 0.5, repeat_mm: 0.01, repeat_deg: 0.005}
  motion: {speed_mm_s: 250, speed_deg_s: 60, settle_s: 0.15}
  time_scale: 0                # 0: moves take no wall time; 1: as long as on the real arm
  # Frames like the webcam's: light blurred by the lens (sharp at focus_mm, softer nearer and
  # further), read and shot noise, exposure drifting from frame to frame, the camera's response
  # (camera.response), then MJPG at jpeg_quality when capture.pixel_format is MJPG (bench/RESULTS.md,
  # "Camera response"). jpeg_quality defaults to 85 for MJPG and 0 for YUYV, focus_mm to 250.
  effects: {blur_sigma_px: 0.7, noise_sigma: 2.0, shot_noise: 0.05, exposure_drift: 0.03, f_number: 2.0,
            gradient_u: 0.08, gradient_v: -0.06, vignetting: 0.08, seed: 1}
  table: {colour_bgr: [168, 172, 170], texture: 0.08, texture_scale_mm: 30, seed: 3}
  scatter: {xy_mm: 15, yaw_deg: 10}   # parts and targets lie this far from where the job expects them
  seed: 1
  reference_marker_at: {xyz_mm: [750, 0, 0], abc_deg: [180, 0, 0]}   # check.marker on the table
