; Rearranging objects that stand in each other's way, for the benchmark problems of
; Lagriffoul, Dantam, Garrett et al. (2018), "Platform-independent benchmarks for task
; and motion planning": non-monotonicity (nonmonotonic.pddl) and sorting in clutter
; (sorting.pddl). The paper's four actions as in pick-place.pddl, and `putback`, which
; puts an object back exactly where it stood at the start (its initial pose).
; rearrange.mapping.yaml says how each action becomes a skelcsp action schema.
;
; What is in whose way is not written in a problem: the motion layer finds it. When a
; step fails and the backend's reasons name another movable object that still stands at
; its start, `skelcsp plan` learns (obstructs ?that ?site) and (blocked ?site): nothing is
; picked up at the item ?site, or put down on or driven to the plane ?site, while it is
; blocked. Picking ?that up unblocks every site it obstructs; putting it down anywhere on
; the plane it started on blocks them again (conditional effects, which Fast Downward's
; cost-optimal search takes). The other learned predicates are those of pick-place.pddl.
(define (domain rearrange)
  (:requirements :strips :typing :negative-preconditions :conditional-effects
                 :action-costs)
  (:types site colour - object
          item plane - site
          robot hand - object)
  (:predicates
    (robot-at ?r - robot ?s - site)       ; the base stands at the site
    (has-hand ?r - robot ?h - hand)
    (empty ?h - hand)
    (holding ?h - hand ?o - item)
    (on ?o - item ?p - plane)
    (at-start ?o - item)                  ; ?o stands where the scene puts it at the start
    (starts-on ?o - item ?p - plane)      ; static: the plane ?o stands on at the start
    (has-colour ?o - item ?c - colour)    ; static, for sorting
    (takes ?p - plane ?c - colour)        ; static: the plane items of that colour go to
    (sorted ?o - item)                    ; ?o is on a plane that takes its colour
    ; learned from failed motion-feasibility checks
    (obstructs ?b - item ?s - site)                ; ?b on its start plane is in the way at ?s
    (blocked ?s - site)                            ; something obstructing ?s is on its start plane
    (blocked-placement ?o - item ?p - plane)       ; ?o cannot be put down on ?p
    (blocked-start ?o - item)                      ; ?o cannot be put back at its start
    (ungraspable ?h - hand ?o - item)              ; ?h cannot pick ?o up
    (no-base-near ?r - robot ?s - site)            ; no base pose to work at ?s
    (no-base-path ?r - robot ?from - site ?to - site)) ; no base path from ?from to ?to
  (:functions
    (total-cost) - number
    (travel-cost ?to - site) - number)     ; cost of driving the base to a site

  (:action movebaseforpickup
    :parameters (?r - robot ?from - site ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?from) (on ?o ?p) (not (blocked ?o))
                       (not (no-base-near ?r ?o)) (not (no-base-path ?r ?from ?o)))
    :effect (and (not (robot-at ?r ?from)) (robot-at ?r ?o)
                 (increase (total-cost) (travel-cost ?o))))

  (:action pickupgeneral
    :parameters (?r - robot ?h - hand ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?o) (has-hand ?r ?h) (empty ?h) (on ?o ?p) (not (blocked ?o))
                       (not (ungraspable ?h ?o)))
    :effect (and (not (empty ?h)) (holding ?h ?o) (not (on ?o ?p)) (not (at-start ?o)) (not (sorted ?o))
                 (forall (?s - site) (when (obstructs ?o ?s) (not (blocked ?s))))
                 (increase (total-cost) 1)))

  (:action movebaseforputdown
    :parameters (?r - robot ?from - site ?h - hand ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?from) (has-hand ?r ?h) (holding ?h ?o) (not (blocked ?p))
                       (not (no-base-near ?r ?p)) (not (no-base-path ?r ?from ?p)))
    :effect (and (not (robot-at ?r ?from)) (robot-at ?r ?p)
                 (increase (total-cost) (travel-cost ?p))))

  (:action putdowngeneral
    :parameters (?r - robot ?h - hand ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?p) (has-hand ?r ?h) (holding ?h ?o) (not (blocked ?p))
                       (not (blocked-placement ?o ?p)))
    :effect (and (not (holding ?h ?o)) (empty ?h) (on ?o ?p)
                 (forall (?c - colour) (when (and (has-colour ?o ?c) (takes ?p ?c)) (sorted ?o)))
                 (forall (?s - site) (when (and (obstructs ?o ?s) (starts-on ?o ?p)) (blocked ?s)))
                 (increase (total-cost) 1)))

  (:action putback
    :parameters (?r - robot ?h - hand ?o - item ?p - plane)
    :precondition (and (robot-at ?r ?p) (has-hand ?r ?h) (holding ?h ?o) (starts-on ?o ?p)
                       (not (blocked-start ?o)))
    :effect (and (not (holding ?h ?o)) (empty ?h) (on ?o ?p) (at-start ?o)
                 (forall (?s - site) (when (obstructs ?o ?s) (blocked ?s)))
                 (increase (total-cost) 1))))
