# A tower of three (scene stack-scene.yaml): box2 on box1, then box3 on box2. The
# second placement is sampled on the top of box2 wherever Ostack put it, and the base
# for it on a ring around that same variable.
skeleton:
  - MoveBaseForPickUp(robot, box2, Binit, Breach)
  - PickUpGeneral(gripper, box2, Hinit, Hpre, Hgrasp, Hpost)
  - MoveBaseForStack(robot, gripper, box2, box1, Breach, Bstack)
  - StackGeneral(gripper, box2, box1, Ostack, Hinit, Hlow, Hplace, Hret)
  - MoveBaseForPickUp(robot, box3, Bstack, Breach2)
  - PickUpGeneral(gripper, box3, Hinit, Hpre2, Hgrasp2, Hpost2)
  - MoveBaseForStack(robot, gripper, box3, box2, Breach2, Bstack2)
  - StackGeneral(gripper, box3, box2, Ostack2, Hinit, Hlow2, Hplace2, Hret2)
