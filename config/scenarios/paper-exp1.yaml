# The paper's first experiment (Section 4, Figure 5): align the camera with a part and pick it.
# The camera starts where the paper's does: the marker seen at cTw as printed in the paper (30
# degrees of tilt, 474 mm away), goal depth h_g = 200 mm, upright (theta_g = 0). The part is then
# placed on a tray. Run with: parapick run config/scenarios/paper-exp1.yaml --cell config/cell.yaml --dry-run

markers:
  - name: hexahedron_top          # the part's top face (the paper gives no size; 50 mm square here)
    size_mm: {width: 50, height: 50}
    appearance: {colour: {hue_deg: [340, 20], saturation: [0.45, 1.0], value: [0.25, 1.0]}}
    symmetry_deg: 90
  - name: tray
    size_mm: {width: 70, height: 45}
    appearance: {colour: {hue_deg: [190, 250], saturation: [0.45, 1.0], value: [0.2, 1.0]}}
    symmetry_deg: 180

parts:
  - name: hexahedron
    marker: hexahedron_top
    at: {xyz_mm: [450, -150, 30], abc_deg: [180, 0, 0]}
    height_mm: 30
    look:
      cam_T_marker:               # the paper's initial cTw, experiment 1
        R: [[0.926577, 0.327094, -0.185648], [-0.209547, 0.858864, 0.467378], [0.312323, -0.394159, 0.864346]]
        t_mm: [61.5127, -121.6251, 474.4364]
    goal: {depth_mm: 200, angle_deg: 0}
    grasp: {xyz_mm: [0, 0, 5]}

targets:
  - name: tray
    marker: tray
    at: {xyz_mm: [450, 150, 0], abc_deg: [180, 0, 0]}
    look: {height_mm: 280}
    goal: {depth_mm: 250}
    place: {xyz_mm: [0, 0, -30]}

sequence:
  - {part: hexahedron, target: tray}

simulation: {scatter: false}      # start exactly from the paper's view
