; The paper's four actions (Lee & Kim 2021, Tables 3-4) at the task level, for Fast
; Downward. Poses are not modelled: where the base stands is a *site* (an item or a
; plane, or a named starting place), and the motion layer binds the actual poses.
; pick-place.mapping.yaml says how each action becomes a skelcsp action schema.
;
; The four `blocked`/`no-` predicates are what the motion layer teaches the planner:
; no problem states them initially; `skelcsp plan` adds them to the initial state when a
; skeleton fails its motion-feasibility check, and every action requires their absence.
(define (domain pick-place)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :action-costs)
  (:types site - object
          item plane - site
          robot hand - object)
  (:predicates
    (robot-at ?r - robot ?s - site)       ; the base stands at the site
    (has-hand ?r - robot ?h - hand)
    (empty ?h - hand)
    (holding ?h - hand ?o - item)
    (on ?o - item ?p - plane)
    ; learned from failed motion-feasibility checks
    (blocked-placement ?o - item ?p - plane)       ; ?o cannot be put down on ?p
    (ungraspable ?h - hand ?o - item)              ; ?h cannot pick ?o up
    (no-base-near ?r - robot ?s - site)            ; no base pose to work at ?s
    (no-base-path ?r - robot ?from - site ?to - site)) ; no base path from ?from to ?to
  (:functions
    (total-cost) - number
    (travel-cost ?to - site) - number)     ; cost of driving the base to a site

  (:action movebaseforpickup
    :parameters (?r - robot ?from - site ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?from) (on ?o ?p)
                       (not (no-base-near ?r ?o)) (not (no-base-path ?r ?from ?o)))
    :effect (and (not (robot-at ?r ?from)) (robot-at ?r ?o)
                 (increase (total-cost) (travel-cost ?o))))

  (:action pickupgeneral
    :parameters (?r - robot ?h - hand ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?o) (has-hand ?r ?h) (empty ?h) (on ?o ?p)
                       (not (ungraspable ?h ?o)))
    :effect (and (not (empty ?h)) (holding ?h ?o) (not (on ?o ?p))
                 (increase (total-cost) 1)))

  (:action movebaseforputdown
    :parameters (?r - robot ?from - site ?h - hand ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?from) (has-hand ?r ?h) (holding ?h ?o)
                       (not (no-base-near ?r ?p)) (not (no-base-path ?r ?from ?p)))
    :effect (and (not (robot-at ?r ?from)) (robot-at ?r ?p)
                 (increase (total-cost) (travel-cost ?p))))

  (:action putdowngeneral
    :parameters (?r - robot ?h - hand ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?p) (has-hand ?r ?h) (holding ?h ?o)
                       (not (blocked-placement ?o ?p)))
    :effect (and (not (holding ?h ?o)) (empty ?h) (on ?o ?p)
                 (increase (total-cost) 1))))
