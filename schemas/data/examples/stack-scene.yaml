# Stacking (docs/coverage.md): three blocks on table01; the skeleton stack-tower.yaml
# puts box2 on box1, then box3 on box2. The blocks shrink upwards, each a little
# narrower than the gripper's opening (0.08 m).
robots:
  robot:
    plugin: mobile-panda
    base: [0.0, 0.0, 0.0]          # x, y, yaw
    pose_ref: Binit
    hands:
      gripper: {pose_ref: Hinit}

planes:
  table01: {center: [1.0, 0.0], size: [0.6, 0.8], height: 0.6}

objects:
  box1: {shape: box, size: [0.07, 0.07, 0.1], on: table01, xy: [0.85, 0.0], color: [0.85, 0.3, 0.25, 1.0]}
  box2: {shape: box, size: [0.06, 0.06, 0.1], on: table01, xy: [0.85, 0.25], color: [0.95, 0.75, 0.2, 1.0]}
  box3: {shape: box, size: [0.05, 0.05, 0.1], on: table01, xy: [0.85, -0.25], color: [0.3, 0.55, 0.85, 1.0]}

sampling:
  preset: D1
