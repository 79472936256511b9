; The paper's Table 2 at the level of pose references: poses are PDDL objects, so Fast
; Downward's plan file (sas_plan) is itself a skelcsp skeleton. Used to test that
; `skelcsp check sas_plan` reads a plan Fast Downward wrote.
(define (domain table2-poses)
  (:requirements :strips :typing)
  (:types robot hand item plane bpose hpose opose)
  (:predicates
    (robot-at ?r - robot ?b - bpose) (hand-at ?h - hand ?p - hpose) (empty ?h - hand)
    (holding ?h - hand ?o - item) (on ?o - item ?p - plane) (at-item ?o - item) (at-plane ?p - plane)
    (reach-pose ?b - bpose ?o - item) (place-base ?b - bpose ?p - plane)
    (grasp-poses ?o - item ?pre ?grasp ?post - hpose)
    (place-poses ?p - plane ?at - opose ?low ?place ?ret - hpose))
  (:action movebaseforpickup
    :parameters (?r - robot ?o - item ?b0 ?b1 - bpose)
    :precondition (and (robot-at ?r ?b0) (reach-pose ?b1 ?o))
    :effect (and (not (robot-at ?r ?b0)) (robot-at ?r ?b1) (at-item ?o)))
  (:action pickupgeneral
    :parameters (?h - hand ?o - item ?h0 ?h1 ?h2 ?h3 - hpose)
    :precondition (and (at-item ?o) (hand-at ?h ?h0) (empty ?h) (grasp-poses ?o ?h1 ?h2 ?h3))
    :effect (and (not (empty ?h)) (holding ?h ?o)))
  (:action movebaseforputdown
    :parameters (?r - robot ?h - hand ?o - item ?p - plane ?b0 ?b1 - bpose)
    :precondition (and (robot-at ?r ?b0) (holding ?h ?o) (place-base ?b1 ?p))
    :effect (and (not (robot-at ?r ?b0)) (robot-at ?r ?b1) (at-plane ?p)))
  (:action putdowngeneral
    :parameters (?h - hand ?o - item ?p - plane ?at - opose ?h0 ?h1 ?h2 ?h3 - hpose)
    :precondition (and (at-plane ?p) (holding ?h ?o) (hand-at ?h ?h0) (place-poses ?p ?at ?h1 ?h2 ?h3))
    :effect (and (not (holding ?h ?o)) (empty ?h) (on ?o ?p))))
