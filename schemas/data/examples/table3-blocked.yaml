# Three tables (the TAMP loop's example, schemas/data/pddl/table3-blocked.pddl): object03
# must go to table02 or table03. A crate covers table02, so the planner's first choice
# (table02 is the nearer one) fails placeableObjectPose; table03 is free.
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
  table03: {center: [0.0, 1.4], size: [0.8, 0.6], height: 0.6}

objects:
  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, 0.25]}
  object02: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.15, -0.2]}
  object03: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.8, 0.0], pose_ref: Oinit}

obstacles:
  crate: {shape: box, size: [0.55, 0.75, 0.2], on: table02, xy: [-1.0, 0.0]}

sampling:
  preset: D1
