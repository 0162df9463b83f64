# parapick job file: parts and targets carrying printed labels instead of solid markers. Each label
# is a 50 mm square printed black on white with a 5 mm band along its outline (`border_mm`); what
# is printed inside (a part number, a code) is ignored by the detector. The second label's
# orientation key is a black dot in the content, near p1: keep the three places where the dot would
# be in the label's other turns free of print. README, "Printed markers with a label inside".

markers:
  - name: label                  # looks the same every 90 degrees
    size_mm: {width: 50, height: 50}
    appearance: dark_on_light
    symmetry_deg: 90
    border_mm: 5
    goal: {depth_mm: 250, angle_deg: 0}

  - name: keyed_label            # a dot in the content makes its orientation unique
    size_mm: {width: 50, height: 50}
    appearance: dark_on_light
    symmetry_deg: 360
    border_mm: 5
    key: {centre_mm: [-12, -12], radius_mm: 3}
    goal: {depth_mm: 250, angle_deg: 0}

parts:
  - {name: bracket, marker: label,       at: {xyz_mm: [350, -180, 20], abc_deg: [180, 0, 0]}, height_mm: 20,
     look: {height_mm: 260}, goal: {depth_mm: 200}, grasp: {xyz_mm: [0, 0, 5]}, approach_mm: 60}
  - {name: housing, marker: keyed_label, at: {xyz_mm: [550, -180, 20], abc_deg: [180, 0, 30]}, height_mm: 20,
     look: {height_mm: 260}, goal: {depth_mm: 200}, grasp: {xyz_mm: [0, 0, 5]}, approach_mm: 60}

targets:
  - {name: tray_a, marker: label,       at: {xyz_mm: [350, 180, 0], abc_deg: [180, 0, 0]},
     look: {height_mm: 280}, goal: {depth_mm: 250}, place: {xyz_mm: [0, 0, -20]}, approach_mm: 60}
  - {name: tray_b, marker: keyed_label, at: {xyz_mm: [550, 180, 0], abc_deg: [180, 0, -20]},
     look: {height_mm: 280}, goal: {depth_mm: 250}, place: {xyz_mm: [0, 0, -20]}, approach_mm: 60}

sequence:
  - {part: bracket, target: tray_a}
  - {part: housing, target: tray_b}

cycles: 1
