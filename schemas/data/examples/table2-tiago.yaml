# The paper's example (Figure 2, Table 2) with a TIAGo: it moves object03 from table01
# to table02 with its Hey5 hand (needs pip install 'skelcsp[robots]').
# Skeleton: table2-tiago.txt.
robots:
  tiago:
    plugin: tiago
    base: [0.0, 0.0, 0.0]          # x, y, yaw
    pose_ref: Binit
    hands:
      gripper: {pose_ref: Hinit}

planes:
  table01: {center: [1.1, 0.0], size: [0.6, 0.8], height: 0.7}
  table02: {center: [-1.1, 0.0], size: [0.6, 0.8], height: 0.7}

objects:
  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.15, 0.25]}
  object02: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.25, -0.2]}
  # tilt: null -- carried at any tilt. From a side grasp at the table to its tuck (which
  # holds the object upright) no arm path keeping it within 15 degrees is found: the
  # wrist (arm_6) runs into its limit on the way (docs/backends.md, "Carrying upright").
  object03: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.9, 0.0], pose_ref: Oinit, tilt: null}

sampling:
  preset: D1
  # The Hey5's collision box reaches 7 cm below its grasp point: grasp 3 cm above the
  # object's centre, or the box would dip into the table (the place poses follow).
  grasp: {heights: [0.03]}
