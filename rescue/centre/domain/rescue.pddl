; The rescue domain: what one agent of the command centre can do towards one goal.
;
; A problem is one agent's: the acting agent is implicit, as the robot is in gripper, so that
; the problems of one step differ only in their initial states and goals and are grounded once.
; Its kind is a fact of the problem: (ambulance), (brigade) or (police).
;
; The centre fills a problem with the predicates below, from what it knows, and carries each
; plan step out by what its action adds (see docs/planner.md, "The rescue domain"):
;   (at ?y)            a move to ?y
;   (unburied ?h)      digging ?h out          (carrying ?c)     loading ?c
;   (delivered ?c)     unloading ?c            (extinguished ?b) putting ?b's fire out
;   (has-water)        filling the tank        (cleared ?r)      clearing ?r's debris
;   (seen ?y)          looking at ?y
; An action may be changed, removed or added, with other predicates of its own, as long as
; what it adds says which of these it is.

(define (domain rescue)
  (:requirements :strips :typing)
  (:types area human - object
          road building - area
          civilian agent - human
          ambulance police brigade - agent)
  (:predicates
    ; The acting agent: what it is, where it is, what it holds.
    (ambulance) (brigade) (police)
    (at ?x - area)
    (carrying ?c - civilian) (empty)
    (has-water)
    ; The roads: the map's links, and the areas that may be left (not known blocked; the
    ; agent's own area and, for a rescue, the human's, can always be left).
    (link ?x ?y - area)
    (open ?x - area)
    ; Humans to dig out or carry.
    (human-at ?h - human ?x - area)
    (buried ?h - human) (unburied ?h - human)
    (delivered ?c - civilian)
    (is-refuge ?x - building)
    ; Fires, water, debris and sight.
    (burning ?b - building) (extinguished ?b - building)
    (in-reach ?x - area ?b - building)
    (water-source ?x - area)
    (debris ?r - road) (cleared ?r - road)
    (clear-reach ?x - area ?r - road)
    (in-view ?x ?y - area)
    (seen ?y - area))

  (:action move
    :parameters (?x ?y - area)
    :precondition (and (at ?x) (link ?x ?y) (open ?x))
    :effect (and (at ?y) (not (at ?x))))

  (:action rescue
    :parameters (?h - human ?x - area)
    :precondition (and (ambulance) (at ?x) (human-at ?h ?x) (buried ?h))
    :effect (and (unburied ?h) (not (buried ?h))))

  (:action load
    :parameters (?c - civilian ?x - area)
    :precondition (and (ambulance) (at ?x) (human-at ?c ?x) (unburied ?c) (empty))
    :effect (and (carrying ?c) (not (human-at ?c ?x)) (not (empty))))

  (:action unload
    :parameters (?c - civilian ?x - building)
    :precondition (and (at ?x) (carrying ?c) (is-refuge ?x))
    :effect (and (human-at ?c ?x) (delivered ?c) (empty) (not (carrying ?c))))

  (:action extinguish
    :parameters (?x - area ?b - building)
    :precondition (and (brigade) (at ?x) (in-reach ?x ?b) (burning ?b) (has-water))
    :effect (and (extinguished ?b) (not (burning ?b))))

  (:action refill
    :parameters (?x - area)
    :precondition (and (brigade) (at ?x) (water-source ?x))
    :effect (has-water))

  (:action clear
    :parameters (?x - area ?r - road)
    :precondition (and (police) (at ?x) (clear-reach ?x ?r) (debris ?r))
    :effect (and (cleared ?r) (not (debris ?r))))

  (:action look
    :parameters (?x ?y - area)
    :precondition (and (at ?x) (in-view ?x ?y))
    :effect (seen ?y)))
