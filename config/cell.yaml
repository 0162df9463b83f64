# parapick cell file: how this cell's hardware is configured.
# Units: mm, px and degrees, as each key's name says. Sections for the robot, gripper, strategy,
# limits and recovery arrive with the alignment loop.

camera:
  # The configured (calibrated) model; the defaults are the paper's Table 1 (720 x 1280 portrait).
  image_size_px: [720, 1280]          # width, height
  intrinsics: {ku: 985.03, kv: 984.62, gamma: 0.0, u0: 378.33, v0: 619.76}
  distortion: [-0.06, 0.09, 0.0, 0.0, 0.0]   # OpenCV order: k1 k2 p1 p2 [k3 [k4 k5 k6]]

detector:
  decimation: 4             # coarse search on every 4th pixel
  min_area_px2: 600         # smaller blobs are reported as too_small
  max_shape_residual: 0.1   # how far the quadrilateral may be from a rigid view of the marker
  max_line_rms_px: 0.6      # how straight each side must be
  min_solidity: 0.9         # blob area / convex hull area (lower: partly hidden)
  min_contrast: 20          # grey levels between marker and background
  border_margin_px: 2       # corners nearer the border than this: touching_border
  ambiguity_margin_px: 10   # two candidates this close in distance from the centre: ambiguous
  edge_half_window_px: 0    # sub-pixel edge profile half-length in px; 0 = measure the blur per side
