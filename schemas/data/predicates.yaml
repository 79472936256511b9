# The predicate catalogue: what each predicate means to the solver (paper, Table 13).
#
#   kind     state: a symbolic fact tracked through the skeleton (robotAt, objectAt, ...);
#            pose:  a pose constraint, checked on candidate poses and used in forward checks;
#            path:  a path constraint, checked only once all its variables are bound.
#   cost     cheap | expensive: cheap pose constraints are checked first.
#   args     ordered name: type. Task types: robot, hand, object, plane.
#            Pose types: base_pose, hand_pose, object_pose.
#   hook     the backend method that decides it (skelcsp.backends.protocol.Backend);
#            its keyword arguments are the arg names below.
#   samples  which argument's domain this predicate generates, with which sampler
#            (settings in the scene's `sampling`), anchored on which argument.
#   world    what of the world the check reads (default both): `objects` resting
#            elsewhere, `held` objects moving with a hand. A pose reference it reads
#            joins the constraint's scope, so reading less keeps a constraint unary.
predicates:
  # -- state --------------------------------------------------------------------------
  robotAt:
    kind: state
    args: {robot: robot, base: base_pose}
    description: The robot's base is at the pose.
  handAt:
    kind: state
    args: {hand: hand, hand_pose: hand_pose}
    description: The hand is at the pose.
  objectAt:
    kind: state
    args: {obj: object, obj_pose: object_pose}
    description: The object rests at the pose.
  graspedBy:
    kind: state
    args: {obj: object, hand: hand, grasp: hand_pose}
    description: The hand holds the object with the grasp it took at the pose.
  empty:
    kind: state
    args: {hand: hand}
    description: The hand holds nothing.
  hasHand:
    kind: state
    args: {robot: robot, hand: hand}
    description: The hand belongs to the robot (static, from the scene).
  stackedOn:
    kind: state
    args: {obj: object, support: object}
    description: The object rests on the support object's top (a stacking action put it there).

  # -- pose constraints ---------------------------------------------------------------
  reachableBasePose:
    kind: pose
    cost: cheap
    args: {robot: robot, obj: object, obj_pose: object_pose, base: base_pose}
    hook: reachable_base_pose
    samples: {arg: base, sampler: base_reach, around: obj_pose}
    description: At the base pose nothing collides and the object is within the arm's reach.
  placeableBasePose:
    kind: pose
    cost: cheap
    args: {robot: robot, obj: object, plane: plane, base: base_pose}
    hook: placeable_base_pose
    samples: {arg: base, sampler: base_place, around: plane}
    description: At the base pose nothing collides and the plane is within the arm's reach.
  graspableHandPose:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, obj: object, obj_pose: object_pose, base: base_pose, hand_pose: hand_pose}
    hook: graspable_hand_pose
    samples: {arg: hand_pose, sampler: grasp, around: obj_pose}
    description: The hand at the pose can grasp the object by closing its fingers; IK exists at the base.
  uprightCarry:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, obj: object, obj_pose: object_pose, grasp: hand_pose}
    hook: upright_carry
    world: []
    description: Holding the object by the grasp, the arm has a travel configuration that keeps it within its tilt bound of upright.
  preGraspableHandPose:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, obj: object, obj_pose: object_pose, base: base_pose, grasp: hand_pose, hand_pose: hand_pose}
    hook: pregraspable_hand_pose
    samples: {arg: hand_pose, sampler: pregrasp, around: obj_pose}
    description: The hand pose is a little farther out than the grasp; IK exists at the base.
  postGraspableHandPose:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, obj: object, obj_pose: object_pose, base: base_pose, grasp: hand_pose, hand_pose: hand_pose}
    hook: postgraspable_hand_pose
    samples: {arg: hand_pose, sampler: postgrasp, around: obj_pose}
    description: The hand pose is a little higher than the grasp; IK exists at the base.
  placeableObjectPose:
    kind: pose
    cost: cheap
    args: {obj: object, plane: plane, obj_pose: object_pose}
    hook: placeable_object_pose
    samples: {arg: obj_pose, sampler: placement, around: plane}
    world: [objects]
    description: The object at the pose rests on the plane and collides with nothing.
  stackableObjectPose:
    kind: pose
    cost: cheap
    args: {obj: object, support: object, support_pose: object_pose, obj_pose: object_pose}
    hook: stackable_object_pose
    samples: {arg: obj_pose, sampler: stack, around: support_pose}
    world: [objects]
    description: The object at the pose rests on the support's flat top, inside its edges, and collides with nothing else.
  placeableHandPose:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, obj: object, obj_pose: object_pose, base: base_pose, hand_pose: hand_pose}
    hook: placeable_hand_pose
    samples: {arg: hand_pose, sampler: place, around: obj_pose}
    description: The hand at the pose puts the held object at the object pose; IK exists at the base.
  lowerableHandPose:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, obj: object, obj_pose: object_pose, base: base_pose, place: hand_pose, hand_pose: hand_pose}
    hook: lowerable_hand_pose
    samples: {arg: hand_pose, sampler: lower, around: obj_pose}
    description: The hand pose is a little higher than the place pose; IK exists at the base.
  retractableHandPose:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, obj: object, obj_pose: object_pose, base: base_pose, place: hand_pose, hand_pose: hand_pose}
    hook: retractable_hand_pose
    samples: {arg: hand_pose, sampler: retract, around: obj_pose}
    description: The hand pose is a little farther out than the place pose; IK exists at the base.

  exchangeableObjectPose:
    kind: pose
    cost: cheap
    args: {robot: robot, obj: object, base: base_pose, obj_pose: object_pose}
    hook: exchangeable_object_pose
    samples: {arg: obj_pose, sampler: handover, around: base}
    world: [objects]
    description: The object at the pose, in the air before the base, is within the arms' reach and touches nothing.
  receivingHandPose:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, obj: object, obj_pose: object_pose, base: base_pose, hand_pose: hand_pose}
    hook: graspable_hand_pose      # the receiver alone, its giver's arm left out
    samples: {arg: hand_pose, sampler: grasp, around: obj_pose}
    description: The hand at the pose can close on the object held out at the exchange pose (the giving arm left out); IK exists at the base.
  givingHandPose:
    kind: pose
    cost: expensive
    args: {robot: robot, hand: hand, receiver: hand, obj: object, obj_pose: object_pose, base: base_pose, take: hand_pose, hand_pose: hand_pose}
    hook: givable_hand_pose
    samples: {arg: hand_pose, sampler: place, around: obj_pose}
    description: The hand at the pose holds the object out at the exchange pose with its grasp while the receiver at its pose closes on it; IK exists for both arms at once and the arms do not collide.

  # -- path constraints ---------------------------------------------------------------
  validBasePath:
    kind: path
    cost: expensive
    args: {robot: robot, start: base_pose, goal: base_pose}
    hook: valid_base_path
    description: A collision-free base path exists between the poses (arm tucked).
  validHandPath:
    kind: path
    cost: expensive
    args: {robot: robot, hand: hand, base: base_pose, start: hand_pose, goal: hand_pose}
    hook: valid_hand_path
    description: A collision-free arm path exists between the hand poses at the base pose.
  validHandPathBeside:
    kind: path
    cost: expensive
    args: {robot: robot, other: hand, other_pose: hand_pose, hand: hand, base: base_pose, start: hand_pose, goal: hand_pose}
    hook: valid_hand_path_beside
    description: A collision-free arm path of the hand between the poses while the robot's other hand stays at its pose.
