# P2 (Table 9): two pick-and-place cycles, object03 then object01 to table02.
skeleton:
  - MoveBaseForPickUp(robot, object03, Binit, Breach1)
  - PickUpGeneral(gripper, object03, Hinit, Hpre1, Hgrasp1, Hpost1)
  - MoveBaseForPutDown(robot, gripper, object03, table02, Breach1, Bplace1)
  - PutDownGeneral(gripper, object03, table02, Oplace1, Hinit, Hlow1, Hplace1, Hret1)
  - MoveBaseForPickUp(robot, object01, Bplace1, Breach2)
  - PickUpGeneral(gripper, object01, Hinit, Hpre2, Hgrasp2, Hpost2)
  - MoveBaseForPutDown(robot, gripper, object01, table02, Breach2, Bplace2)
  - PutDownGeneral(gripper, object01, table02, Oplace2, Hinit, Hlow2, Hplace2, Hret2)
