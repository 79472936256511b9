; The paper's Table 2 task: move object03 from table01 to table02.
; Scene: schemas/data/examples/table2-scene.yaml (the built-in one). The first plan is
; motion-feasible.
(define (problem table2)
  (:domain pick-place)
  (:objects
    robot - robot
    gripper - hand
    start - site
    object01 object02 object03 - item
    table01 table02 - plane)
  (:init
    (robot-at robot start) (has-hand robot gripper) (empty gripper)
    (on object01 table01) (on object02 table01) (on object03 table01)
    (= (total-cost) 0)
    (= (travel-cost start) 1)
    (= (travel-cost object01) 1) (= (travel-cost object02) 1) (= (travel-cost object03) 1)
    (= (travel-cost table01) 1) (= (travel-cost table02) 2))
  (:goal (on object03 table02))
  (:metric minimize (total-cost)))
