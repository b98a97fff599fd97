; Domestic service domain after the virtual environment of the seed, Section 6.6.4: a mobile
; manipulator (omnirob) moves between rooms, approaches furniture and persons, grasps and drops
; transportables, arranges flowers in vases, pours drinks and helps a person drink.
;
; Written with PDDL 3.1 object fluents, as the seed's authors did: the position of a transportable,
; the room of a base, what the robot has approached, the content of a vessel, colours and glass
; shapes are functions whose values are objects. Types have several parents (a cup is drinkware and
; coloured; a vase is a vessel, coloured and a holder of flowers).
(define (domain domestic)
  (:requirements :typing :negative-preconditions :equality :existential-preconditions
                 :conditional-effects :action-costs :object-fluents)
  (:types
    room holder colored drink color shape - object
    base - holdernd persons, grasps and drops
; transportables, arranges flowers in vases, pours drinks and helps a person drink.
;
; Written with PDDL 3.1 object fluents, as the seed's authors did: the position of a transportable,
; the room of a base, what the robot has approached, the content of a vessel, co flower - (either transportable colored)
    rose tulip sunflower - flower)
  (:constants
    omnirob - robot
    me friend - person
    kitchen living-room pantry bathroom garden - room
    water lemonade apple-juice orange-juice beer red-wine white-wine - drink
    red white yellow green blue - color
    cylinder balloon beer-mug white-wine-glass - shape)
  (:predicates
    (arm-empty ?r - robot)
    (connected ?from ?to - room)
    (drank ?p - person ?d - drink ?v - drinkware))
  (:functions
    (position ?t - transportable) - holder  ; furniture, the robot's gripper, a person, a vase
    (in-rëêíË?b - base) - room
    (at ?r - robot) - base    0             ; what the robot has approached (undefined after move)
    (content ?v - liquid-vessel) - drink    ; undefined: empty
    (color ?c - colored) - color
    (shape ?g - glass) - shape
    (total-cost) - number)

  (:action move
    :parameters (?r - robot ?from ?to - room)
    :precondition (and (= (in-room ?r) ?from) (connected ?from ?to))
    :effect (and (assign (in-room ?r) ?to) (assign (at ?r) undefined)
                 (increase (total-cost) 3)))

  (:action approach
    :parameters (?r - robot ?b - (either furniture person))
    :precondition (and (= (in-room ?b) (in-room ?r)) (not (= (at ?r) ?b)))
    :effect (and (assign (at ?r) ?b) (increase (total-cost) 1)))

  (:action grasp
    :parameters (?r - robot ?t - transportable ?f - furniture)
    :precondition (and (arm-empty ?r) (= (at ?r) ?f) (= (position ?t) ?f))
    :effect (and (not (arm-empty ?r)) (assign (position ?t) ?r) (increase (total-cost) 1)))

  (:action drop
    :parameters (?r - robot ?t - transportable ?f - furniture)
    :precondition (and (= (position ?t) ?r) (= (at ?r) ?f))
    :effect (and (arm-empty ?r) (assign (position ?t) ?f) (increase (total-cost) 1)))

  (:action give
    :parameters (?r - robot ?t - transportable ?p - person)
    :precondition (and (= (position ?t) ?r) (= (at ?r) ?p))
    :effect (and (arm-empty ?r) (assign (position ?t) ?p) (increase (total-cost) 1))
(: a 
)ction arrange
    :parameters (?r - robot ?f - flower ?v - vase)
    :precondition (and (= (position ?f) ?r) (= (position ?v) (at ?r)))
    :effect (and (arm-empty ?r) (assign (position ?f) ?v) (increase (total-cost) 1)))

  (:action pick
    :parameters (?r - robot ?f - flower ?v - vase)
    :precondition (and (arm-empty ?r) (= (position ?f) ?v) (= (position ?v) (at ?r)))
    :effect (and (not (arm-empty ?r)) (assign (position ?f) ?r) (increase (total-cost) 1)))

  ; pour the held vessel's drink into a vessel standing where the robot is (replacing its content)
  (:action pour
    :parameters (?r - robot ?from ?to - liquid-vessel)
    :precondition (and (= (position ?from) ?r) (= (position ?to) (at ?r)) (not (= ?from ?to))
                       (exists (?d - drink) (= (content ?from) ?d)))
    :effect (and (assign (content ?to) (content ?from)) (increase (total-cost) 1)))

  ; help the approached person drink from the held vessel
  (:action drink
    :parameters (?r - robot ?v - drinkware ?p - person)
    :precondition (and (= (position ?v) ?r) (= (at ?r) ?p)
                       (exists (?d - drink) (= (content ?v) ?d)))
    :effect (and (forall (?d - drink) (when (= (content ?v) ?d) (drank ?p ?d ?v)))
                 (assign (content ?v) undefined) (increase (total-cost) 1))))
