# The paper's second experiment (Section 4, Figure 6): align the camera with a square place
# location and place the part on it. The camera starts at the paper's cTw for the square (45
# degrees of tilt, 564 mm away), goal depth h_g = 300 mm, upright. The part is picked first.
# Run with: parapick run config/scenarios/paper-exp2.yaml --cell config/cell.yaml --dry-run

markers:
  - name: block_top
    size_mm: {width: 70, height: 45}
    appearance: {colour: {hue_deg: [190, 250], saturation: [0.45, 1.0], value: [0.2, 1.0]}}
    symmetry_deg: 180
  - name: square                  # the place location's square (the paper gives no size; 60 mm here)
    size_mm: {width: 60, height: 60}
    appearance: {colour: {hue_deg: [340, 20], saturation: [0.45, 1.0], value: [0.25, 1.0]}}
    symmetry_deg: 90

parts:
  - name: block
    marker: block_top
    at: {xyz_mm: [400, -200, 20], abc_deg: [180, 0, 0]}
    height_mm: 20
    look: {height_mm: 260}
    goal: {depth_mm: 200}
    grasp: {xyz_mm: [0, 0, 5]}

targets:
  - name: square_slot
    marker: square
    at: {xyz_mm: [450, 60, 0], abc_deg: [180, 0, 0]}
    look:
      cam_T_marker:               # the paper's initial cTw, experiment 2
        R: [[0.987708, -0.001122, -0.156303], [-0.108232, 0.716561, -0.689076], [0.112774, 0.697523, 0.707632]]
        t_mm: [122.4860, -153.3283, 564.0036]
    goal: {depth_mm: 300, angle_deg: 0}
    place: {xyz_mm: [0, 0, -20]}

sequence:
  - {part: block, target: square_slot}

simulation: {scatter: false}
