# No motion-feasible plan (schemas/data/pddl/table3-infeasible.pddl): object03 must go to
# table02 or table03. A crate covers table02 (no placement), and a barrier fences table03
# in, so the base can stand nowhere near it (no put-down base pose).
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
  # A low barrier (0.25 m) 0.7 m around table03's centre, where its base poses are sampled.
  barrier_south: {shape: box, size: [1.45, 0.05, 0.25], xyz: [0.0, 0.7, 0.125]}
  barrier_north: {shape: box, size: [1.45, 0.05, 0.25], xyz: [0.0, 2.1, 0.125]}
  barrier_east: {shape: box, size: [0.05, 1.45, 0.25], xyz: [0.7, 1.4, 0.125]}
  barrier_west: {shape: box, size: [0.05, 1.45, 0.25], xyz: [-0.7, 1.4, 0.125]}

sampling:
  preset: D1
