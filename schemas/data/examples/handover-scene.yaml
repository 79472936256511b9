# Handing over (docs/coverage.md): the PR2 takes the bottle from table01 with its right
# gripper and hands it to its left one in front of its chest, the base standing still
# (handover.yaml; needs pip install 'skelcsp[robots]').
robots:
  pr2:
    plugin: pr2
    base: [0.0, 0.0, 0.0]          # x, y, yaw
    pose_ref: Binit
    hands:
      rgripper: {pose_ref: Hinit_r}
      lgripper: {pose_ref: Hinit_l}

planes:
  table01: {center: [0.75, -0.4], size: [0.5, 0.5], height: 0.6}

objects:
  # A flat bottle: the gripper closes across its 5 cm only, on its +y or -y face, and
  # it stands turned so that its -y face looks at the PR2. Tall enough for two hands:
  # side grasps 5 cm below and above its middle.
  bottle: {shape: box, size: [0.05, 0.1, 0.2], on: table01, xy: [0.6, -0.3], yaw: -1.5707963,
           grasp: {heights: [-0.05, 0.05]}, color: [0.3, 0.55, 0.85, 1.0]}

sampling:
  preset: D1
  # Hand-overs ahead of the chest and 15 cm to its right (the giver's side), the bottle
  # held out as it stood (its -y face to the right); one back-off and one lift per grasp.
  handover: {distances: [0.45, 0.55], offsets: [-0.15, 0.0], heights: [1.0], turns: 1}
  pregrasp: {distances: [0.1]}
  postgrasp: {heights: [0.1]}
