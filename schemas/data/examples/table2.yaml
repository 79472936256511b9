# The paper's Table 2 skeleton: move object03 from table01 to table02.
skeleton:
  - MoveBaseForPickUp(robot, object03, Binit, Breach)
  - PickUpGeneral(gripper, object03, Hinit, Hpre, Hgrasp, Hpost)
  - MoveBaseForPutDown(robot, gripper, object03, table02, Breach, Bplace)
  - PutDownGeneral(gripper, object03, table02, Oplace, Hinit, Hlow, Hplace, Hret)
