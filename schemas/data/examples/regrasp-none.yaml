# The can straight from the bin to the shelf (scene regrasp-scene.yaml): the bin admits
# only a top grasp, the shelf's roof only a side one, so this is infeasible, and the
# reason names the grasp held. regrasp.yaml changes the grasp on the way.
skeleton:
  - MoveBaseForPickUp(robot, can, Binit, Breach)
  - PickUpGeneral(gripper, can, Hinit, Hpre, Hgrasp, Hpost)
  - MoveBaseForPutDown(robot, gripper, can, shelf, Breach, Bplace)
  - PutDownGeneral(gripper, can, shelf, Oplace, Hinit, Hlow, Hplace, Hret)
