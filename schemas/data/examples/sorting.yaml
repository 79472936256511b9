# The sorting benchmark problem in clutter (Lagriffoul et al. 2018; pddl/sorting.pddl):
# two red and two blue cans in a row on table01, the reds to go to table02, the blues to
# table03. A grey carton stands in front of each red can: those must be moved out of the
# way first.
robots:
  robot:
    plugin: mobile-panda
    base: [0.0, 0.0, 0.0]          # x, y, yaw
    pose_ref: Binit
    hands:
      gripper: {pose_ref: Hinit}

planes:
  table01: {center: [1.0, 0.0], size: [0.6, 0.8], height: 0.6}
  table02: {center: [-1.0, 0.7], size: [0.6, 0.6], height: 0.6}
  table03: {center: [-1.0, -0.7], size: [0.6, 0.6], height: 0.6}

objects:
  # A row 17 cm apart: no hand fits between two cans, so each is taken from the front.
  red1: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, 0.255], color: [0.85, 0.25, 0.2, 1.0]}
  blue1: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, 0.085], color: [0.25, 0.45, 0.85, 1.0]}
  red2: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, -0.085], color: [0.85, 0.25, 0.2, 1.0]}
  blue2: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [1.05, -0.255], color: [0.25, 0.45, 0.85, 1.0]}
  # The clutter: a grey carton 25 cm in front of each red can, where the forearm passes.
  carton1: {shape: box, size: [0.05, 0.05, 0.1], on: table01, xy: [0.8, 0.255], color: [0.6, 0.6, 0.6, 1.0]}
  carton2: {shape: box, size: [0.05, 0.05, 0.1], on: table01, xy: [0.8, -0.085], color: [0.6, 0.6, 0.6, 1.0]}

obstacles:
  # A backsplash along table01 and a bookend at each end of the row: nothing is taken
  # from behind or from the side.
  wall: {shape: box, size: [0.02, 0.8, 0.3], on: table01, xy: [1.21, 0.0]}
  bookend_n: {shape: box, size: [0.2, 0.02, 0.2], on: table01, xy: [1.1, 0.375]}
  bookend_s: {shape: box, size: [0.2, 0.02, 0.2], on: table01, xy: [1.1, -0.375]}

sampling:
  preset: D1
