# The Franka Panda of pybullet_data on a holonomic box base.
name: mobile-panda
urdf:
  package: pybullet_data
  path: franka_panda/panda.urdf
base:
  type: holonomic
  size: [0.5, 0.5, 0.25]
  mount: [0.1, 0.0, 0.25]
hands:
  gripper:
    arm_joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
    end_effector: panda_grasptarget
    finger_joints: [panda_finger_joint1, panda_finger_joint2]
    finger_open: [0.04, 0.04]
    opening: 0.08
    gripper_links: [panda_hand, panda_leftfinger, panda_rightfinger]
    tuck: [2.8, 0.0, -0.09, -3.05, 1.41, 0.69, -1.96]
    ik_seeds:
      - [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
reach_radius: 0.85
allowed_collisions:
  - [base, panda_link0]
  - [panda_link7, panda_hand]
  - [panda_hand, panda_leftfinger]
  - [panda_hand, panda_rightfinger]
