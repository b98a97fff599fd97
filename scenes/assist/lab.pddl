; The seed's laboratory for the real-robot experiments (Section 6.6, Figure 6.7): two shelves and a
; table as places for manipulation, the user in a wheelchair, one room. The drinking task of
; Section 6.6.3: fill the empty cup from the bottle, help the user drink, put the cup on the table
; and the bottle back on its shelf. The fetch-and-carry experiment (Section 6.6.2) replaces the
; goal and places the objects at random (`mobimo assist experiment fetch-and-carry`).
(define (problem lab-drinking)
  (:domain domestic)
  (:objects
    lab-table - table
    shelf-left shelf-right - shelf
    b1 - bottle
    c1 c2 - cup
    g1 - glass)
  (:init
    (= (in-room lab-table) living-room) (= (in-room shelf-left) living-room)
    (= (in-room shelf-right) living-room)
    (= (in-room omnirob) living-room) (arm-empty omnirob)
    (= (in-room me) living-room) (= (in-room friend) garden)
    (connected living-room garden) (connected garden living-room)
    (= (position b1) shelf-right) (= (content b1) water)
    (= (position c1) shelf-left) (= (color c1) red)
    (= (position c2) lab-table) (= (color c2) blue)
    (= (position g1) shelf-right) (= (shape g1) cylinder))
  (:goal (and (drank me water c1) (= (position c1) lab-table) (= (position b1) shelf-right)))
  (:metric minimize (total-cost)))
