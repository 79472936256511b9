# PAL Robotics' TIAGo with the Hey5 hand, as example-robot-data ships it
# (pip install 'skelcsp[robots]'). The URDF contains the mobile base (PMB-2): its root
# base_footprint is placed on the floor at the base pose, no box is added.
name: tiago
urdf:
  package: example-robot-data
  path: robots/tiago_description/robots/tiago.urdf
base:
  type: holonomic
  urdf_is_base: true
  size: [0.54, 0.54, 0.3]          # footprint of the PMB-2 base, for drawings and turns
  mount: [0.0, 0.0, 0.0]           # base_footprint lies on the floor
  # The shoulder (arm_1_joint) with the torso at 0.15: x -0.062 + 0.155, z 0.89.
  reach_origin: [0.09, 0.0, 0.89]
hands:
  gripper:
    arm_joints: [arm_1_joint, arm_2_joint, arm_3_joint, arm_4_joint, arm_5_joint,
                 arm_6_joint, arm_7_joint]
    # PAL's grasp point hand_grasping_frame lies 0.13 m out along the fingers and 0.02 m
    # in front of the palm. Its frame is the palm's: fingers along x, palm facing +y (the
    # fingers curl that way), thumb towards +z. The convention's frame approaches with
    # the palm (z = +y), closes across the curled fingers (y = +x) and has the thumb up
    # (x = +z): R = Rz(0) Ry(-90°) Rx(-90°). Its origin is 4 cm further out: the checks
    # keep the hand open (fingers straight, at 0), and an object of the opening's width
    # centred there clears the open fingers (measured in both engines; at PAL's point a
    # 5 cm box cuts into the finger roots).
    end_effector: hand_grasping_frame
    tool_frame: {xyz: [0.0, 0.04, 0.0], rpy: [-1.5707963267948966, -1.5707963267948966, 0.0]}
    opening: 0.06
    # The palm and every finger link: a held object rests against them.
    gripper_links: [hand_palm_link, hand_thumb_link, hand_index_link, hand_mrl_link,
                    hand_thumb_abd_link, hand_thumb_virtual_1_link, hand_thumb_flex_1_link,
                    hand_thumb_virtual_2_link, hand_thumb_flex_2_link,
                    hand_index_abd_link, hand_index_virtual_1_link, hand_index_flex_1_link,
                    hand_index_virtual_2_link, hand_index_flex_2_link, hand_index_virtual_3_link,
                    hand_index_flex_3_link,
                    hand_middle_abd_link, hand_middle_virtual_1_link, hand_middle_flex_1_link,
                    hand_middle_virtual_2_link, hand_middle_flex_2_link, hand_middle_virtual_3_link,
                    hand_middle_flex_3_link,
                    hand_ring_abd_link, hand_ring_virtual_1_link, hand_ring_flex_1_link,
                    hand_ring_virtual_2_link, hand_ring_flex_2_link, hand_ring_virtual_3_link,
                    hand_ring_flex_3_link,
                    hand_little_abd_link, hand_little_virtual_1_link, hand_little_flex_1_link,
                    hand_little_virtual_2_link, hand_little_flex_2_link, hand_little_virtual_3_link,
                    hand_little_flex_3_link]
    # The hand raised beside the head at 1.25 m, level (thumb up), inside the footprint:
    # a held object rides upright above table height through base moves, touching
    # nothing in either engine (boxes up to 0.06 x 0.06 x 0.2 m held 5 cm off centre).
    # PAL's "home" pose (0.2, -1.34, -0.2, 1.94, -1.57, 1.37, 0) folds the hand down by
    # the torso, palm sideways: its little finger's convex hull touches the torso in
    # PyBullet, and a held object lies across the torso column.
    tuck: [0.529, 0.299, -3.23, 1.784, -0.949, 1.077, 1.404]
reach_radius: 1.0                  # shoulder to grasp point, stretched: about 0.9 m
fixed_joints:
  torso_lift_joint: 0.15
  head_1_joint: 0.0
  head_2_joint: 0.0
# A box of 0.2 x 0.115 x 0.18 m around the whole hand, for MoveIt's safety margin: it
# encloses the grasp point, so every grasped object would touch it.
ignore_links: [hand_safety_box]
# From tiago_description/config/collision/collision_parameters.yaml (its blacklist): the
# wrist's force-torque sensor sits inside the last arm links by design.
allowed_collisions:
  - [arm_2_link, torso_lift_link]
  - [arm_5_link, wrist_ft_link]
  - [arm_5_link, wrist_ft_tool_link]
  - [arm_6_link, wrist_ft_link]
  - [arm_6_link, wrist_ft_tool_link]
  - [arm_tool_link, wrist_ft_link]
  - [wrist_ft_link, wrist_ft_tool_link]
