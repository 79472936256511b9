# Willow Garage's PR2, as example-robot-data ships it (pip install 'skelcsp[robots]'):
# the robot of Lee & Kim's experiments. The URDF contains the mobile base: its root
# base_footprint is placed on the floor at the base pose (x, y, yaw), no box is added.
name: pr2
urdf:
  package: example-robot-data
  path: robots/pr2_description/urdf/pr2.urdf
  # MoveIt's pairs that are adjacent, touch by design or never can (1163 pairs).
  srdf: robots/pr2_description/srdf/pr2.srdf
base:
  type: holonomic
  urdf_is_base: true
  size: [0.668, 0.668, 0.3]        # footprint of base_link, for drawings and turns
  mount: [0.0, 0.0, 0.0]           # base_footprint lies on the floor
  # Between the shoulders (torso_lift_link at x -0.05, shoulders 0.79 m up plus the torso).
  reach_origin: [-0.05, 0.0, 0.99]
hands:
  # Both arms are hands. Their tool frames (r/l_gripper_tool_frame, between the
  # fingertips) approach along x with the fingers closing along y; tool_frame turns them
  # to the convention (z approach, y closing): a pitch of +90 degrees.
  rgripper:
    arm_joints: [r_shoulder_pan_joint, r_shoulder_lift_joint, r_upper_arm_roll_joint,
                 r_elbow_flex_joint, r_forearm_roll_joint, r_wrist_flex_joint, r_wrist_roll_joint]
    end_effector: r_gripper_tool_frame
    tool_frame: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 1.5707963267948966, 0.0]}
    # The parallel gripper: both fingers and both tips at 0.548 rad (their upper limit)
    # open it fully; the tips turn the other way, so the pads stay parallel.
    finger_joints: [r_gripper_l_finger_joint, r_gripper_r_finger_joint,
                    r_gripper_l_finger_tip_joint, r_gripper_r_finger_tip_joint]
    finger_open: [0.548, 0.548, 0.548, 0.548]
    # Measured: a box 0.1 m deep fits up to 0.085 m wide in DART (meshes), 0.07 m in
    # PyBullet (convex hulls of the finger links reach inwards).
    opening: 0.07
    gripper_links: [r_gripper_palm_link, r_gripper_l_finger_link, r_gripper_r_finger_link,
                    r_gripper_l_finger_tip_link, r_gripper_r_finger_tip_link]
    # Upper arm down, forearm folded up, the gripper level beside the torso at 0.84 m:
    # inside the footprint to 3 cm, touching nothing (convex hulls included) with the
    # other arm tucked and a 0.06 x 0.06 x 0.2 m object in either hand. (The SRDF's
    # tuck_right_arm/tuck_left_arm cross the forearms in front of the torso: their
    # convex hulls overlap in PyBullet.)
    tuck: [-0.16, 1.375, -0.633, -2.321, 1.084, -2.085, 0.174]
  lgripper:
    arm_joints: [l_shoulder_pan_joint, l_shoulder_lift_joint, l_upper_arm_roll_joint,
                 l_elbow_flex_joint, l_forearm_roll_joint, l_wrist_flex_joint, l_wrist_roll_joint]
    end_effector: l_gripper_tool_frame
    tool_frame: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 1.5707963267948966, 0.0]}
    finger_joints: [l_gripper_l_finger_joint, l_gripper_r_finger_joint,
                    l_gripper_l_finger_tip_joint, l_gripper_r_finger_tip_joint]
    finger_open: [0.548, 0.548, 0.548, 0.548]
    opening: 0.07
    gripper_links: [l_gripper_palm_link, l_gripper_l_finger_link, l_gripper_r_finger_link,
                    l_gripper_l_finger_tip_link, l_gripper_r_finger_tip_link]
    # The right arm's tuck mirrored (pan, rolls negated).
    tuck: [0.16, 1.375, 0.633, -2.321, -1.084, -2.085, -0.174]
reach_radius: 1.2                  # shoulder to fingertips 1.0 m, plus half the shoulder span
fixed_joints:
  torso_lift_joint: 0.2
  head_pan_joint: 0.0
  head_tilt_joint: 0.0
  laser_tilt_mount_joint: 0.0
