# The non-monotonic benchmark problem (Lagriffoul et al. 2018; pddl/nonmonotonic.pddl):
# the target must go onto the shelf, an alcove walled at the back and sides, and a board
# stands at the shelf's front edge, as tall as a hand over it would have to reach. The
# board must be moved away for the target to go in, and the goal wants it back where it
# stood.
robots:
  robot:
    plugin: mobile-panda
    base: [0.0, 0.0, 0.0]          # x, y, yaw
    pose_ref: Binit
    hands:
      gripper: {pose_ref: Hinit}

planes:
  table01: {center: [1.0, 0.0], size: [0.6, 0.8], height: 0.6}
  shelf: {center: [-1.0, 0.0], size: [0.4, 0.6], height: 0.6}

objects:
  target: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.8, 0.0],
           color: [0.3, 0.7, 0.35, 1.0]}
  # Too wide to grasp across, but a top grasp closes across its 4 cm.
  board: {shape: box, size: [0.04, 0.5, 0.22], on: shelf, xy: [-0.83, 0.0],
          grasp: {types: [top]}, color: [0.85, 0.3, 0.25, 1.0]}

obstacles:
  # The alcove: walls at the back and at both sides of the shelf, 1.2 m high.
  wall_back: {shape: box, size: [0.05, 0.8, 1.2], xyz: [-1.235, 0.0, 0.6]}
  wall_n: {shape: box, size: [0.5, 0.05, 1.2], xyz: [-1.0, 0.335, 0.6]}
  wall_s: {shape: box, size: [0.5, 0.05, 1.2], xyz: [-1.0, -0.335, 0.6]}

sampling:
  preset: D1
  # Four directions around each table, one back-off and one lift per grasp, three
  # placements per row: a plan that fails here is proven so over every combination.
  base_reach: {distances: [0.6, 0.75], angles: 4}
  base_place: {distances: [0.6, 0.75], angles: 4}
  pregrasp: {distances: [0.1]}
  postgrasp: {heights: [0.1]}
  lower: {heights: [0.1]}
  retract: {distances: [0.1]}
  placement: {rows: 2, columns: 3}
