# The paper's four action schemas (Tables 3-4), parameters in the order of Table 2.
#
# A precondition is a string `predicate(arg, ...)` over the action's parameters and extra
# variables (bound by matching state facts, like objLoc below), or a mapping
#   {holds: "<precondition>", during: ["<atom>", ...]}
# where `during` lists facts that already hold while that check runs (the action's
# intermediate state: after the grasp the object moves with the hand).
# Effects are atoms, `not <atom>` deletes. `orders_with: next` ranks the action's
# variables together with the next action's (where the base must stand depends on what
# the hand does there): this gives the paper's Table 8.
name: pick-and-place
catalogue: predicates.yaml

actions:
  MoveBaseForPickUp:
    parameters: {robot: robot, obj: object, baseLoc0: base_pose, baseLoc1: base_pose}
    orders_with: next
    preconditions:
      - robotAt(robot, baseLoc0)
      - objectAt(obj, objLoc)
      - reachableBasePose(robot, obj, objLoc, baseLoc1)
      - validBasePath(robot, baseLoc0, baseLoc1)
    effects:
      - not robotAt(robot, baseLoc0)
      - robotAt(robot, baseLoc1)

  PickUpGeneral:
    parameters: {hand: hand, obj: object, handPose0: hand_pose, handPose1: hand_pose,
                 handPose2: hand_pose, handPose3: hand_pose}
    preconditions:
      - empty(hand)
      - hasHand(robot, hand)
      - robotAt(robot, baseLoc)
      - objectAt(obj, objLoc)
      - handAt(hand, handPose0)
      - graspableHandPose(robot, hand, obj, objLoc, baseLoc, handPose2)
      - preGraspableHandPose(robot, hand, obj, objLoc, baseLoc, handPose2, handPose1)
      - holds: postGraspableHandPose(robot, hand, obj, objLoc, baseLoc, handPose2, handPose3)
        during: ["graspedBy(obj, hand, handPose2)", "not objectAt(obj, objLoc)"]
      - validHandPath(robot, hand, baseLoc, handPose0, handPose1)
      - validHandPath(robot, hand, baseLoc, handPose1, handPose2)
      - holds: validHandPath(robot, hand, baseLoc, handPose2, handPose3)
        during: ["graspedBy(obj, hand, handPose2)", "not objectAt(obj, objLoc)"]
      - holds: validHandPath(robot, hand, baseLoc, handPose3, handPose0)
        during: ["graspedBy(obj, hand, handPose2)", "not objectAt(obj, objLoc)"]
    effects:
      - graspedBy(obj, hand, handPose2)
      - not empty(hand)
      - not objectAt(obj, objLoc)

  MoveBaseForPutDown:
    parameters: {robot: robot, hand: hand, obj: object, plane: plane,
                 baseLoc0: base_pose, baseLoc1: base_pose}
    orders_with: next
    preconditions:
      - robotAt(robot, baseLoc0)
      - hasHand(robot, hand)
      - graspedBy(obj, hand, grasp)
      - placeableBasePose(robot, obj, plane, baseLoc1)
      - validBasePath(robot, baseLoc0, baseLoc1)
    effects:
      - not robotAt(robot, baseLoc0)
      - robotAt(robot, baseLoc1)

  PutDownGeneral:
    parameters: {hand: hand, obj: object, plane: plane, objLoc: object_pose,
                 handPose0: hand_pose, handPose1: hand_pose, handPose2: hand_pose,
                 handPose3: hand_pose}
    preconditions:
      - hasHand(robot, hand)
      - graspedBy(obj, hand, grasp)
      - robotAt(robot, baseLoc)
      - handAt(hand, handPose0)
      - placeableObjectPose(obj, plane, objLoc)
      - placeableHandPose(robot, hand, obj, objLoc, baseLoc, handPose2)
      - lowerableHandPose(robot, hand, obj, objLoc, baseLoc, handPose2, handPose1)
      - holds: retractableHandPose(robot, hand, obj, objLoc, baseLoc, handPose2, handPose3)
        during: ["not graspedBy(obj, hand, grasp)", "objectAt(obj, objLoc)"]
      - validHandPath(robot, hand, baseLoc, handPose0, handPose1)
      - validHandPath(robot, hand, baseLoc, handPose1, handPose2)
      - holds: validHandPath(robot, hand, baseLoc, handPose2, handPose3)
        during: ["not graspedBy(obj, hand, grasp)", "objectAt(obj, objLoc)"]
      - holds: validHandPath(robot, hand, baseLoc, handPose3, handPose0)
        during: ["not graspedBy(obj, hand, grasp)", "objectAt(obj, objLoc)"]
    effects:
      - not graspedBy(obj, hand, grasp)
      - objectAt(obj, objLoc)
      - empty(hand)
