; The non-monotonic benchmark problem (Lagriffoul et al. 2018), scene
; schemas/data/examples/nonmonotonic.yaml: the target onto the shelf, and the board that
; stands at the shelf's front at its start again. The first plan carries the target
; straight there; its motion check fails on the board, and the planner learns
; (obstructs board shelf). The next plan moves the board away first and puts it back
; after: a plan that undoes a goal fact that held at the start.
(define (problem nonmonotonic)
  (:domain rearrange)
  (:objects
    robot - robot
    gripper - hand
    start - site
    target board - item
    table01 shelf - plane)
  (:init
    (robot-at robot start) (has-hand robot gripper) (empty gripper)
    (on target table01) (on board shelf)
    (at-start target) (at-start board)
    (starts-on target table01) (starts-on board shelf)
    (= (total-cost) 0)
    (= (travel-cost start) 1)
    (= (travel-cost target) 1) (= (travel-cost board) 1)
    (= (travel-cost table01) 1) (= (travel-cost shelf) 1))
  (:goal (and (on target shelf) (on board shelf) (at-start board)))
  (:metric minimize (total-cost)))
