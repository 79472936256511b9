# Hand the bottle over from the right gripper to the left one (scene handover-scene.yaml):
# picked from table01 where the PR2 stands, then held out at Oexchange, in the air before
# the base, where the left gripper takes it while the right one still holds it.
skeleton:
  - PickUpGeneral(rgripper, bottle, Hinit_r, Hpre, Hgrasp, Hpost)
  - HandOver(pr2, rgripper, lgripper, bottle, Oexchange, Hinit_r, Hinit_l, Hgive, Htake)
