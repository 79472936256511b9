# The paper's example (Figure 2, Table 2): the robot moves object03 from table01 to
# table02. Obstacle level O1 (no obstacles); see table2-O2.yaml and table2-O3.yaml.
robots:
  robot:
    plugin: mobile-panda
    base: [0.0, 0.0, 0.0]          # x, y, yaw
    pose_ref: Binit
    hands:
      gripper: {pose_ref: Hinit}

planes:
  table01: {center: [1.0, 0.0], size: [0.6, 0.8], height: 0.6}
  table02: {center: [-1.0, 0.0], size: [0.6, 0.8], height: 0.6}

objects:
  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, 0.25]}
  object02: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.15, -0.2]}
  object03: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.8, 0.0], pose_ref: Oinit}

sampling:
  preset: D1
