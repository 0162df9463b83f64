# parapick scene file: a 9 x 6 chessboard (inner corners, 20 mm squares) on the table, for trying
# `parapick calibrate camera` on rendered views. Render several with different camera poses.
camera:
  image_size_px: [720, 1280]
  intrinsics: {ku: 985.03, kv: 984.62, gamma: 0.0, u0: 378.33, v0: 619.76}
  distortion: [-0.06, 0.09, 0.0, 0.0, 0.0]

camera_pose:
  look_from_mm: [100, -40, 330]
  look_at_mm: [80, -50, 0]
  roll_deg: 90

table: {colour_bgr: [120, 124, 122], texture: 0.05, texture_scale_mm: 30, seed: 3}
effects: {blur_sigma_px: 0.7, noise_sigma: 2.0, seed: 5}

objects:
  - chessboard: {inner_corners: [9, 6], square_mm: 20}
    pose: {xyz_mm: [0, 0, 0], abc_deg: [180, 0, 0]}
