# The paper's example (Figure 2, Table 2): the robot moves object03 from table01 to
# table02. Obstacle level O2: three obstacles on each table (Table 11).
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

obstacles:
  box1: {shape: box, size: [0.06, 0.06, 0.15], on: table01, xy: [1.0, -0.05]}
  box2: {shape: box, size: [0.06, 0.06, 0.15], on: table01, xy: [1.2, 0.1]}
  box3: {shape: cylinder, size: [0.06, 0.15], on: table01, xy: [0.9, 0.3]}
  box4: {shape: box, size: [0.06, 0.06, 0.15], on: table02, xy: [-1.0, 0.0]}
  box5: {shape: box, size: [0.06, 0.06, 0.15], on: table02, xy: [-1.2, 0.3]}
  box6: {shape: cylinder, size: [0.06, 0.15], on: table02, xy: [-0.8, -0.3]}

sampling:
  preset: D1
