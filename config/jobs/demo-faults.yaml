# parapick job file: the demo job with two failures rehearsed in the simulated cell, for trying
# `parapick review` and the failure snapshots (README, "Reviewing a shift"):
#   - blue_block's marker is not on the table (a removed marker): its pick finds nothing;
#   - the fake robot reports a fault at its 22nd move, during green_block's operation.
# The simulation: section is for dry runs only. Everything else is config/jobs/demo.yaml.

markers:
  - name: square                 # a red 60 mm square: looks the same every 90 degrees
    size_mm: {width: 60, height: 60}
    appearance: {colour: {hue_deg: [340, 20], saturation: [0.45, 1.0], value: [0.25, 1.0]}}
    symmetry_deg: 90
    goal: {depth_mm: 250, angle_deg: 0}

  - name: rectangle              # a blue 70 x 45 mm rectangle: the same every 180 degrees
    size_mm: {width: 70, height: 45}
    appearance: {colour: {hue_deg: [190, 250], saturation: [0.45, 1.0], value: [0.2, 1.0]}}
    symmetry_deg: 180
    goal: {depth_mm: 250, angle_deg: 0}

  - name: skewed                 # a green parallelogram, 60 x 40 mm, leaning 20 degrees
    corners_mm: [[-37.279, -20.0], [22.721, -20.0], [37.279, 20.0], [-22.721, 20.0]]
    appearance: {colour: {hue_deg: [80, 150], saturation: [0.45, 1.0], value: [0.2, 1.0]}}
    symmetry_deg: 180
    goal: {depth_mm: 250, angle_deg: 0}

  - name: keyed                  # a dark 50 mm square with a light dot near p1: unique orientation
    size_mm: {width: 50, height: 50}
    appearance: dark_on_light
    symmetry_deg: 360
    key: {centre_mm: [-12, -12], radius_mm: 5}
    goal: {depth_mm: 250, angle_deg: 0}

parts:                           # `at`: where the part's marker is expected (base frame)
  - {name: red_block,   marker: square,    at: {xyz_mm: [300, -180, 20], abc_deg: [180, 0, 0]}, height_mm: 20,
     look: {height_mm: 260}, goal: {depth_mm: 200}, grasp: {xyz_mm: [0, 0, 5]}, approach_mm: 60}
  - {name: blue_block,  marker: rectangle, at: {xyz_mm: [450, -180, 20], abc_deg: [180, 0, 0]}, height_mm: 20,
     look: {height_mm: 260}, goal: {depth_mm: 200}, grasp: {xyz_mm: [0, 0, 5]}, approach_mm: 60}
  - {name: green_block, marker: skewed,    at: {xyz_mm: [600, -180, 20], abc_deg: [180, 0, 0]}, height_mm: 20,
     look: {height_mm: 260}, goal: {depth_mm: 200}, grasp: {xyz_mm: [0, 0, 5]}, approach_mm: 60}

targets:                         # `place`: where the part's marker goes, in the target marker's frame
  - {name: slot_red,   marker: square,    at: {xyz_mm: [300, 180, 0], abc_deg: [180, 0, 0]},
     look: {height_mm: 280}, goal: {depth_mm: 250}, place: {xyz_mm: [0, 0, -20]}, approach_mm: 60}
  - {name: slot_blue,  marker: rectangle, at: {xyz_mm: [450, 180, 0], abc_deg: [180, 0, 0]},
     look: {height_mm: 280}, goal: {depth_mm: 250}, place: {xyz_mm: [0, 0, -20]}, approach_mm: 60}
  - {name: slot_green, marker: skewed,    at: {xyz_mm: [600, 180, 0], abc_deg: [180, 0, 0]},
     look: {height_mm: 280}, goal: {depth_mm: 250}, place: {xyz_mm: [0, 0, -20]}, approach_mm: 60}

sequence:
  - {part: red_block, target: slot_red}
  - {part: blue_block, target: slot_blue}
  - {part: green_block, target: slot_green}

cycles: 1

simulation:
  missing: [blue_block]
  robot_fault_at_moves: [22]
