# Stack the block on the peg (scene stack-unstable.yaml): the peg's 3 cm top is too small
# for the block's 6 cm footprint, so the skeleton is infeasible and the reason says so.
skeleton:
  - MoveBaseForPickUp(robot, block, Binit, Breach)
  - PickUpGeneral(gripper, block, Hinit, Hpre, Hgrasp, Hpost)
  - MoveBaseForStack(robot, gripper, block, peg, Breach, Bstack)
  - StackGeneral(gripper, block, peg, Ostack, Hinit, Hlow, Hplace, Hret)
