; No motion-feasible plan: object03 must end on table02 or table03. Scene:
; schemas/data/examples/table3-infeasible.yaml, where a crate covers table02 and a barrier
; fences table03 in. The loop learns one fact from each failed plan until the planner
; finds no plan, and reports every plan tried with the reason it failed.
(define (problem table3-infeasible)
  (:domain pick-place)
  (:objects
    robot - robot
    gripper - hand
    start - site
    object01 object02 object03 - item
    table01 table02 table03 - plane)
  (:init
    (robot-at robot start) (has-hand robot gripper) (empty gripper)
    (on object01 table01) (on object02 table01) (on object03 table01)
    (= (total-cost) 0)
    (= (travel-cost start) 1)
    (= (travel-cost object01) 1) (= (travel-cost object02) 1) (= (travel-cost object03) 1)
    (= (travel-cost table01) 1) (= (travel-cost table02) 2) (= (travel-cost table03) 3))
  (:goal (or (on object03 table02) (on object03 table03)))
  (:metric minimize (total-cost)))
