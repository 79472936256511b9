# Infeasible on purpose: a low wall stands on the floor along the near side of table01,
# so the robot finds no base pose from which to reach object03.
robots:
  robot:
    plugin: mobile-panda
    base: [0.0, 0.0, 0.0]
    pose_ref: Binit
planes:
  table01: {center: [1.0, 0.0], size: [0.6, 0.8], height: 0.6}
  table02: {center: [-1.0, 0.0], size: [0.6, 0.8], height: 0.6}
objects:
  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, 0.25]}
  object02: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.15, -0.2]}
  object03: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.8, 0.0], pose_ref: Oinit}
obstacles:
  wall: {shape: box, size: [0.3, 2.4, 0.5], xyz: [0.45, 0.0, 0.25]}
