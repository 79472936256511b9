# Re-grasping (docs/coverage.md): the can stands in a bin on table01, whose walls leave
# room only for a top grasp; it must go onto the low shelf, under whose roof only a side
# grasp fits. regrasp.yaml puts it down on table01 outside the bin and takes it again from
# the side; regrasp-none.yaml, without that, is infeasible.
robots:
  robot:
    plugin: mobile-panda
    base: [0.0, 0.0, 0.0]          # x, y, yaw
    pose_ref: Binit
    hands:
      gripper: {pose_ref: Hinit}

planes:
  table01: {center: [1.0, 0.0], size: [0.6, 0.8], height: 0.6}
  shelf: {center: [1.0, -1.4], size: [0.3, 0.6], height: 0.6}

objects:
  can: {shape: box, size: [0.05, 0.05, 0.12], on: table01, xy: [0.8, 0.0], pose_ref: Oinit,
        grasp: {types: [side, top], rolls: 1}, color: [0.3, 0.55, 0.85, 1.0]}

obstacles:
  # The bin: four walls 9 cm high, 4 cm from the can's faces (its top at 0.72 m).
  bin_n: {shape: box, size: [0.15, 0.01, 0.09], on: table01, xy: [0.8, 0.07]}
  bin_s: {shape: box, size: [0.15, 0.01, 0.09], on: table01, xy: [0.8, -0.07]}
  bin_e: {shape: box, size: [0.01, 0.13, 0.09], on: table01, xy: [0.87, 0.0]}
  bin_w: {shape: box, size: [0.01, 0.13, 0.09], on: table01, xy: [0.73, 0.0]}
  # The shelf's roof, 5 cm above a can standing on the shelf, on two posts at the back:
  # the shelf opens towards -x, as table01 does.
  roof: {shape: box, size: [0.3, 0.6, 0.02], xyz: [1.0, -1.4, 0.781]}
  post_n: {shape: box, size: [0.03, 0.03, 0.17], xyz: [1.135, -1.115, 0.685]}
  post_s: {shape: box, size: [0.03, 0.03, 0.17], xyz: [1.135, -1.685, 0.685]}

sampling:
  preset: D1
  # Four directions around each table, one back-off and one lift per grasp, three
  # placements per table: proving that no grasp works visits every combination (and
  # plans a base path for each pair of base poses); these keep that to seconds. A can
  # goes under the roof lowered from 3 cm above its placement.
  base_reach: {distances: [0.6, 0.75], angles: 4}
  base_place: {distances: [0.6, 0.75], angles: 4}
  pregrasp: {distances: [0.1]}
  postgrasp: {heights: [0.1]}
  lower: {heights: [0.03]}
  retract: {distances: [0.1]}
  placement: {rows: 1, columns: 3}
