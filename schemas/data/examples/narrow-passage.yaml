# A room split by a wall whose only doorway is 0.40 m wide; the robot's base is 0.50 m
# wide, so it cannot reach table01 and the objects on it. `skelcsp check
# examples/table2.yaml --scene examples/narrow-passage.yaml` is INFEASIBLE: every base
# path to object03 fails, "not connected" on the backend's floor map, naming the doorway
# as the narrowest place of the widest way. The PDDL problem table2.pddl runs on it too.
robots:
  robot:
    plugin: mobile-panda
    base: [-1.5, 0.0, 0.0]         # x, y, yaw
    pose_ref: Binit
    hands:
      gripper: {pose_ref: Hinit}

planes:
  table01: {center: [1.5, 0.0], size: [0.6, 0.8], height: 0.6}
  table02: {center: [-1.5, -1.3], size: [0.8, 0.6], height: 0.6}

objects:
  object01: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.55, 0.25]}
  object02: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.65, -0.2]}
  object03: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.3, 0.0], pose_ref: Oinit}

obstacles:
  # The room: 5 m x 4 m inside, walls 0.1 m thick and 1 m high.
  wall_n: {shape: box, size: [5.2, 0.1, 1.0], xyz: [0.0, 2.05, 0.5]}
  wall_s: {shape: box, size: [5.2, 0.1, 1.0], xyz: [0.0, -2.05, 0.5]}
  wall_e: {shape: box, size: [0.1, 4.0, 1.0], xyz: [2.55, 0.0, 0.5]}
  wall_w: {shape: box, size: [0.1, 4.0, 1.0], xyz: [-2.55, 0.0, 0.5]}
  # The dividing wall at x = 0, open between y = 0.8 and y = 1.2.
  divider_s: {shape: box, size: [0.1, 2.8, 1.0], xyz: [0.0, -0.6, 0.5]}
  divider_n: {shape: box, size: [0.1, 0.8, 1.0], xyz: [0.0, 1.6, 0.5]}

sampling:
  preset: D1
