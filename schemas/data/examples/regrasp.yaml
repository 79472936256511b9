# The can from the bin to the shelf with a re-grasp (scene regrasp-scene.yaml): taken
# from the top out of the bin, put down on table01 beside it and taken again (Hgrasp2,
# from the side), then put under the shelf's roof.
skeleton:
  - MoveBaseForPickUp(robot, can, Binit, Breach)
  - PickUpGeneral(gripper, can, Hinit, Hpre, Hgrasp, Hpost)
  - RegraspGeneral(gripper, can, table01, Oregrasp, Hinit, Hlow, Hplace, Hret, Hpre2, Hgrasp2, Hpost2)
  - MoveBaseForPutDown(robot, gripper, can, shelf, Breach, Bplace)
  - PutDownGeneral(gripper, can, shelf, Oplace, Hinit, Hlow2, Hplace2, Hret2)
