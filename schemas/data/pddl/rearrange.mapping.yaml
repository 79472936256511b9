# How the task-level PDDL domain rearrange.pddl maps onto skelcsp's action schemas
# (../pick-place.yaml); the keys are those of pick-place.mapping.yaml. Two more sources:
#   initial <p>   (for an object pose) the scene's initial pose of the object that PDDL
#                 parameter names: `putback` puts the object exactly where it stood
#   ?culprit      (in a learned fact) the movable object the failing checks' reasons
#                 name most, other than the step's own and any an earlier step moved:
#                 what stands in the way at its start
# A `learn` entry may hold several facts, learned together, and a list of entries: the
# first that applies (one naming ?culprit needs a culprit) and teaches something new.
domain: ../pick-place.yaml

types: {robot: robot, hand: hand, item: object, plane: plane}

actions:
  movebaseforpickup:
    action: MoveBaseForPickUp
    parameters: [r, from, o, p]
    args: {robot: r, obj: o, baseLoc0: current, baseLoc1: new Breach}
    learn:
      validBasePath: (no-base-path ?r ?from ?o)
      "*": (no-base-near ?r ?o)

  pickupgeneral:
    action: PickUpGeneral
    parameters: [r, h, o, p]
    args: {hand: h, obj: o, handPose0: current, handPose1: new Hpre, handPose2: new Hgrasp,
           handPose3: new Hpost}
    learn:
      "*": ["(obstructs ?culprit ?o) (blocked ?o)", (ungraspable ?h ?o)]

  movebaseforputdown:
    action: MoveBaseForPutDown
    parameters: [r, from, h, o, p]
    args: {robot: r, hand: h, obj: o, plane: p, baseLoc0: current, baseLoc1: new Bplace}
    learn:
      validBasePath: (no-base-path ?r ?from ?p)
      "*": ["(obstructs ?culprit ?p) (blocked ?p)", (no-base-near ?r ?p)]

  putdowngeneral:
    action: PutDownGeneral
    parameters: [r, h, o, p]
    args: {hand: h, obj: o, plane: p, objLoc: new Oplace, handPose0: current,
           handPose1: new Hlow, handPose2: new Hplace, handPose3: new Hret}
    learn:
      "*": ["(obstructs ?culprit ?p) (blocked ?p)", (blocked-placement ?o ?p)]

  putback:
    action: PutDownGeneral
    parameters: [r, h, o, p]
    args: {hand: h, obj: o, plane: p, objLoc: initial o, handPose0: current,
           handPose1: new Hlow, handPose2: new Hplace, handPose3: new Hret}
    learn:
      "*": (blocked-start ?o)
