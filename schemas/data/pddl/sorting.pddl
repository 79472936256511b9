; The sorting benchmark problem in clutter (Lagriffoul et al. 2018), scene
; schemas/data/examples/sorting.yaml: two red and two blue cans from table01, the reds to
; table02 and the blues to table03; a grey carton stands in front of each red can.
; The clutter is stated: the obstructs/blocked facts a failed pick of a red can teaches.
; sorting-unknown.pddl leaves them out for the loop to find, at the price of two failed
; 16-step plans.
(define (problem sorting)
  (:domain rearrange)
  (:objects
    robot - robot
    gripper - hand
    start - site
    red1 red2 blue1 blue2 carton1 carton2 - item
    table01 table02 table03 - plane
    red blue - colour)
  (:init
    (robot-at robot start) (has-hand robot gripper) (empty gripper)
    (on red1 table01) (on red2 table01) (on blue1 table01) (on blue2 table01)
    (on carton1 table01) (on carton2 table01)
    (at-start red1) (at-start red2) (at-start blue1) (at-start blue2)
    (at-start carton1) (at-start carton2)
    (starts-on red1 table01) (starts-on red2 table01) (starts-on blue1 table01)
    (starts-on blue2 table01) (starts-on carton1 table01) (starts-on carton2 table01)
    (has-colour red1 red) (has-colour red2 red) (has-colour blue1 blue) (has-colour blue2 blue)
    (takes table02 red) (takes table03 blue)
    (obstructs carton1 red1) (blocked red1) (obstructs carton2 red2) (blocked red2)
    (= (total-cost) 0)
    (= (travel-cost start) 1)
    (= (travel-cost red1) 1) (= (travel-cost red2) 1) (= (travel-cost blue1) 1)
    (= (travel-cost blue2) 1) (= (travel-cost carton1) 1) (= (travel-cost carton2) 1)
    (= (travel-cost table01) 1) (= (travel-cost table02) 1) (= (travel-cost table03) 1))
  (:goal (and (sorted red1) (sorted red2) (sorted blue1) (sorted blue2)))
  (:metric minimize (total-cost)))
