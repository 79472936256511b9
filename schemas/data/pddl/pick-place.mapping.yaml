# How the task-level PDDL domain pick-place.pddl maps onto skelcsp's action schemas
# (../pick-place.yaml). `skelcsp plan` reads the file next to the PDDL domain named
# <domain>.mapping.yaml, or the one given with --mapping.
#
#   domain      the YAML domain, relative to this file (default: the built-in one)
#   types       PDDL type -> task type (robot, hand, object, plane); PDDL objects of these
#               types must be named in the scene
#   actions     one entry per PDDL action:
#     action      the YAML action schema it becomes
#     parameters  names for the PDDL action's parameters, in order (their number is
#                 checked against the PDDL domain)
#     args        every parameter of the YAML schema, from
#                   <parameter>   a PDDL parameter (a task argument: robot, hand, ...)
#                   current       the pose reference the state holds for it now (the YAML
#                                 schema's state precondition that names it tells which:
#                                 robotAt(robot, baseLoc0) -> where the base stands)
#                   new <Name>    a fresh pose reference: <Name>, then <Name>2, <Name>3 ...
#                                 when the plan needs another one
#     learn       when this step is the one whose motion check fails: the failing
#                 predicate (from the catalogue; `*` for any other) -> the PDDL fact added
#                 to the problem's initial state, over the PDDL parameters (?name)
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
      "*": (ungraspable ?h ?o)

  movebaseforputdown:
    action: MoveBaseForPutDown
    parameters: [r, from, h, o, p]
    args: {robot: r, hand: h, obj: o, plane: p, baseLoc0: current, baseLoc1: new Bplace}
    learn:
      validBasePath: (no-base-path ?r ?from ?p)
      "*": (no-base-near ?r ?p)

  putdowngeneral:
    action: PutDownGeneral
    parameters: [r, h, o, p]
    args: {hand: h, obj: o, plane: p, objLoc: new Oplace, handPose0: current,
           handPose1: new Hlow, handPose2: new Hplace, handPose3: new Hret}
    learn:
      "*": (blocked-placement ?o ?p)
