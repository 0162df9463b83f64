# Twelve tool poses around a chessboard centred at (550, 0, 0) on the table, the camera of
# config/cell.yaml 380 to 450 mm from it, tilted 15 to 30 degrees about different axes and
# turned about its optical axis: what `parapick calibrate hand-eye --collect` drives through.
# For a real cell, jog to such poses around your board and record them here.
poses:
  - {xyz_mm: [525.71, -11.61, 286.66], abc_deg: [-179.399, 14.988, 19.510]}
  - {xyz_mm: [517.82, 76.25, 285.57], abc_deg: [164.649, 12.977, -3.528]}
  - {xyz_mm: [483.62, 154.29, 256.69], abc_deg: [155.233, -3.521, -20.393]}
  - {xyz_mm: [412.73, 106.65, 264.17], abc_deg: [150.095, 2.499, 21.524]}
  - {xyz_mm: [392.96, 51.12, 280.76], abc_deg: [169.493, -10.766, 1.984]}
  - {xyz_mm: [354.69, 55.84, 266.71], abc_deg: [-177.678, -19.870, -19.614]}
  - {xyz_mm: [330.80, -69.92, 256.83], abc_deg: [179.462, -24.995, 18.463]}
  - {xyz_mm: [340.42, -111.46, 263.16], abc_deg: [-155.756, -18.233, -8.020]}
  - {xyz_mm: [440.69, -33.69, 264.23], abc_deg: [-165.126, 1.965, -20.166]}
  - {xyz_mm: [484.81, -126.91, 260.85], abc_deg: [-160.040, -1.296, 20.753]}
  - {xyz_mm: [544.84, -92.66, 292.38], abc_deg: [-161.566, 17.190, 5.626]}
  - {xyz_mm: [614.22, -5.15, 309.59], abc_deg: [176.955, 29.859, -18.911]}
