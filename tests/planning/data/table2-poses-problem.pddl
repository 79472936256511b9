(define (problem table2-poses)
  (:domain table2-poses)
  (:objects robot - robot gripper - hand object03 - item table01 table02 - plane
            Binit Breach Bplace - bpose Hinit Hpre Hgrasp Hpost Hlow Hplace Hret - hpose
            Oplace - opose)
  (:init (robot-at robot Binit) (hand-at gripper Hinit) (empty gripper) (on object03 table01)
         (reach-pose Breach object03) (place-base Bplace table02)
         (grasp-poses object03 Hpre Hgrasp Hpost) (place-poses table02 Oplace Hlow Hplace Hret))
  (:goal (on object03 table02)))
