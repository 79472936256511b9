# The paper's example (Figure 2, Table 2) with its robot: the PR2 moves object03 from
# table01 to table02 with its right gripper (needs pip install 'skelcsp[robots]').
# The scene of table2-scene.yaml with the robot swapped: the PR2's torso is held at
# 0.2 m (plugins/robots/pr2.yaml), from where it reaches these 0.6 m tables.
# Skeleton: table2-pr2.txt.
robots:
  pr2:
    plugin: pr2
    base: [0.0, 0.0, 0.0]          # x, y, yaw
    pose_ref: Binit
    hands:
      rgripper: {pose_ref: Hinit}

planes:
  table01: {center: [1.0, 0.0], size: [0.6, 0.8], height: 0.6}
  table02: {center: [-1.0, 0.0], size: [0.6, 0.8], height: 0.6}

objects:
  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, 0.25]}
  object02: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.15, -0.2]}
  object03: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.8, 0.0], pose_ref: Oinit}

sampling:
  preset: D1
