# Stack the block on the ball (scene stack-unstable.yaml): a sphere has no flat top
# to rest on, so the skeleton is infeasible and the reason says so.
skeleton:
  - MoveBaseForPickUp(robot, block, Binit, Breach)
  - PickUpGeneral(gripper, block, Hinit, Hpre, Hgrasp, Hpost)
  - MoveBaseForStack(robot, gripper, block, ball, Breach, Bstack)
  - StackGeneral(gripper, block, ball, Ostack, Hinit, Hlow, Hplace, Hret)
