# parapick scene file: a simulated view for `parapick render`.
# World frame: the table top is z = 0, z up. A marker lying face up on the table has
# abc_deg [180, 0, C] (HIWIN A/B/C, R = Rz(C) Ry(B) Rx(A)): its z axis points into the table, away
# from a camera above it, as the marker frame requires; C turns it on the table.

markers_from: ../jobs/demo.yaml

camera:          # the TRUE camera; the cell file's configured one may differ (calibration error)
  image_size_px: [720, 1280]
  intrinsics: {ku: 985.03, kv: 984.62, gamma: 0.0, u0: 378.33, v0: 619.76}
  distortion: [-0.06, 0.09, 0.0, 0.0, 0.0]

camera_pose:     # world_T_cam, looking down at the table from 260 mm, slightly oblique
  look_from_mm: [15, -40, 260]
  look_at_mm: [5, 0, 0]
  roll_deg: 4

table: {colour_bgr: [168, 172, 170], texture: 0.08, texture_scale_mm: 30, seed: 3}

effects: {blur_sigma_px: 0.7, noise_sigma: 2.0, gain: 1.0, gradient_u: 0.10, gradient_v: -0.08, vignetting: 0.10, seed: 11}

objects:
  - marker: square
    colour_bgr: [40, 40, 200]
    pose: {xyz_mm: [8, 4, 0], abc_deg: [180, 0, 12]}
  - marker: rectangle
    colour_bgr: [200, 95, 30]
    pose: {xyz_mm: [-42, 112, 0], abc_deg: [180, 0, -25]}
  - marker: skewed
    colour_bgr: [60, 170, 40]
    pose: {xyz_mm: [48, 118, 0], abc_deg: [180, 0, 40]}
  - marker: keyed
    colour_bgr: [45, 45, 45]
    pose: {xyz_mm: [10, -118, 0], abc_deg: [180, 0, 70]}
  - distractor: screwdriver
    polygon_mm: [[-90, -4], [-20, -4], [-20, 4], [-90, 4]]
    colour_bgr: [30, 150, 220]
    pose: {xyz_mm: [-40, -60, 8], abc_deg: [180, 0, 30]}
