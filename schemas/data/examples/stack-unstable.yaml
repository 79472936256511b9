# Stacking onto supports that cannot take a block (docs/coverage.md): a peg whose top is
# narrower than the block, and a ball, whose top is not flat. stack-on-peg.yaml and
# stack-on-ball.yaml are infeasible, each with that reason.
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
  block: {shape: box, size: [0.06, 0.06, 0.1], on: table01, xy: [0.85, 0.25], color: [0.95, 0.75, 0.2, 1.0]}
  peg: {shape: box, size: [0.03, 0.03, 0.1], on: table01, xy: [0.85, 0.0], color: [0.85, 0.3, 0.25, 1.0]}
  ball: {shape: sphere, size: [0.08], on: table01, xy: [0.85, -0.25], color: [0.3, 0.55, 0.85, 1.0]}

sampling:
  preset: D1
