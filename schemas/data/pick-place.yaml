# The paper's four action schemas (Tables 3-4), parameters in the order of Table 2, then
# the three kinds of constraint its Table 12 leaves out, as action schemas over the same
# catalogue: stacking (MoveBaseForStack, StackGeneral), re-grasping (RegraspGeneral) and
# handing over (HandOver). docs/coverage.md says what each needed.
#
# A state precondition may be negated, `not stackedOn(above, obj)`: it holds when no fact
# matches, a name nothing binds matching any value. A deleted effect's unbound names
# match any value too: `not stackedOn(obj, below)` drops whatever obj rested on.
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
      - not stackedOn(above, obj)      # a stack is not carried: take the top off first
      - handAt(hand, handPose0)
      - graspableHandPose(robot, hand, obj, objLoc, baseLoc, handPose2)
      - uprightCarry(robot, hand, obj, objLoc, handPose2)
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
      - not stackedOn(obj, below)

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

  # -- stacking: the support's top is the placement surface ------------------------------
  # The placement is sampled on the top of the object below, relative to that object's
  # pose (a variable if it was placed earlier in the skeleton), so a tower follows its
  # base wherever that was put. The base stands within reach of the support.
  MoveBaseForStack:
    parameters: {robot: robot, hand: hand, obj: object, support: object,
                 baseLoc0: base_pose, baseLoc1: base_pose}
    orders_with: next
    preconditions:
      - robotAt(robot, baseLoc0)
      - hasHand(robot, hand)
      - graspedBy(obj, hand, grasp)
      - objectAt(support, supportLoc)
      - reachableBasePose(robot, support, supportLoc, baseLoc1)
      - validBasePath(robot, baseLoc0, baseLoc1)
    effects:
      - not robotAt(robot, baseLoc0)
      - robotAt(robot, baseLoc1)

  StackGeneral:
    parameters: {hand: hand, obj: object, support: object, objLoc: object_pose,
                 handPose0: hand_pose, handPose1: hand_pose, handPose2: hand_pose,
                 handPose3: hand_pose}
    preconditions:
      - hasHand(robot, hand)
      - graspedBy(obj, hand, grasp)
      - robotAt(robot, baseLoc)
      - handAt(hand, handPose0)
      - objectAt(support, supportLoc)
      - stackableObjectPose(obj, support, supportLoc, objLoc)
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
      - stackedOn(obj, support)
      - empty(hand)

  # -- re-grasping: put the object down and take it again, at the same base -------------
  # The arm goes tuck -> lower -> place -> retract -> pre-grasp -> grasp -> post-grasp ->
  # tuck. The new grasp is sampled around the placement among the object's grasps (its
  # `grasp` types), so it may approach from another side or from the top.
  RegraspGeneral:
    parameters: {hand: hand, obj: object, plane: plane, objLoc: object_pose,
                 handPose0: hand_pose, handPose1: hand_pose, handPose2: hand_pose,
                 handPose3: hand_pose, handPose4: hand_pose, handPose5: hand_pose,
                 handPose6: hand_pose}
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
      - holds: graspableHandPose(robot, hand, obj, objLoc, baseLoc, handPose5)
        during: ["not graspedBy(obj, hand, grasp)", "objectAt(obj, objLoc)"]
      - holds: preGraspableHandPose(robot, hand, obj, objLoc, baseLoc, handPose5, handPose4)
        during: ["not graspedBy(obj, hand, grasp)", "objectAt(obj, objLoc)"]
      - holds: postGraspableHandPose(robot, hand, obj, objLoc, baseLoc, handPose5, handPose6)
        during: ["not graspedBy(obj, hand, grasp)", "graspedBy(obj, hand, handPose5)"]
      - validHandPath(robot, hand, baseLoc, handPose0, handPose1)
      - validHandPath(robot, hand, baseLoc, handPose1, handPose2)
      - holds: validHandPath(robot, hand, baseLoc, handPose2, handPose3)
        during: ["not graspedBy(obj, hand, grasp)", "objectAt(obj, objLoc)"]
      - holds: validHandPath(robot, hand, baseLoc, handPose3, handPose4)
        during: ["not graspedBy(obj, hand, grasp)", "objectAt(obj, objLoc)"]
      - holds: validHandPath(robot, hand, baseLoc, handPose4, handPose5)
        during: ["not graspedBy(obj, hand, grasp)", "objectAt(obj, objLoc)"]
      - holds: validHandPath(robot, hand, baseLoc, handPose5, handPose6)
        during: ["not graspedBy(obj, hand, grasp)", "graspedBy(obj, hand, handPose5)"]
      - holds: validHandPath(robot, hand, baseLoc, handPose6, handPose0)
        during: ["not graspedBy(obj, hand, grasp)", "graspedBy(obj, hand, handPose5)"]
    effects:
      - not graspedBy(obj, hand, grasp)
      - graspedBy(obj, hand, handPose5)

  # -- handing over: from one hand of a robot to another, the base standing still --------
  # At the exchange the object is in the air before the base (objLoc); the receiver can
  # close on it there (takePose, checked alone first), and the giver holds it there
  # (givePose, its grasp around objLoc) with the receiver's arm out at takePose.
  # The giver's arm goes out carrying; the receiver's comes in beside it; then the giver's
  # goes back beside the receiver's, and the receiver's back carrying.
  HandOver:
    parameters: {robot: robot, giver: hand, receiver: hand, obj: object, objLoc: object_pose,
                 giverPose0: hand_pose, receiverPose0: hand_pose, givePose: hand_pose,
                 takePose: hand_pose}
    preconditions:
      - robotAt(robot, baseLoc)
      - hasHand(robot, giver)
      - hasHand(robot, receiver)
      - graspedBy(obj, giver, grasp)
      - empty(receiver)
      - handAt(giver, giverPose0)
      - handAt(receiver, receiverPose0)
      - exchangeableObjectPose(robot, obj, baseLoc, objLoc)
      - receivingHandPose(robot, receiver, obj, objLoc, baseLoc, takePose)
      - givingHandPose(robot, giver, receiver, obj, objLoc, baseLoc, takePose, givePose)
      - validHandPath(robot, giver, baseLoc, giverPose0, givePose)
      - validHandPathBeside(robot, giver, givePose, receiver, baseLoc, receiverPose0, takePose)
      - holds: validHandPathBeside(robot, receiver, takePose, giver, baseLoc, givePose, giverPose0)
        during: ["not graspedBy(obj, giver, grasp)", "graspedBy(obj, receiver, takePose)"]
      - holds: validHandPath(robot, receiver, baseLoc, takePose, receiverPose0)
        during: ["not graspedBy(obj, giver, grasp)", "graspedBy(obj, receiver, takePose)"]
    effects:
      - not graspedBy(obj, giver, grasp)
      - graspedBy(obj, receiver, takePose)
      - empty(giver)
      - not empty(receiver)
