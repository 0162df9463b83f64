# parapick job file: the markers the demo job works with.
# Corner order (DESIGN.md): p1 top-left, p2 top-right, p3 bottom-right, p4 bottom-left as the
# camera sees the marker in the goal view; x along p1->p2, y along p2->p3, in mm, centred.
# Parts, place targets and the operation sequence arrive with the alignment loop.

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
