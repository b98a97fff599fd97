; Study task S1 of the seed (Section 6.6.4): Move the robot to the garden.
; The scene follows the virtual environment of Figure 6.9 (five rooms, six pieces of furniture).
(define (problem domestic-s1)
  (:domain domestic)
  (:objects
    dining-table couch-table - table
    shelf-left shelf-right bathroom-shelf - shelf
    flowerbed - flowerbed
    b1 b2 b3 b4 b5 - bottle
    c1 c2 c3 - cup
    g1 g2 g3 g4 g5 - glass
    v1 v2 v3 - vase
    r1 r2 - rose
    t1 t2 - tulip
    s1 - sunflower)
  (:init
    (connected kitchen living-room) (connected living-room kitchen)
    (connected living-room pantry) (connected pantry living-room)
    (connected living-room bathroom) (connected bathroom living-room)
    (connected living-room garden) (connected garden living-room)
    (connected kitchen garden) (connected garden kitchen)
    (= (in-room dining-table) kitchen) (= (in-room couch-table) living-room)
    (= (in-room shelf-left) pantry) (= (in-room shelf-right) pantry)
    (= (in-room bathroom-shelf) bathroom) (= (in-room flowerbed) garden)
    (= (in-room omnirob) kitchen) (arm-empty omnirob)
    (= (in-room me) living-room) (= (in-room friend) garden)
    (= (position b1) dining-table) (= (content b1) water)
    (= (position b2) shelf-right) (= (content b2) red-wine)
    (= (position b3) shelf-left) (= (content b3) beer)
    (= (position b4) dining-table) (= (content b4) apple-juice)
    (= (position b5) couch-table) (= (content b5) lemonade)
    (= (position c1) dining-table) (= (color c1) red) (= (content c1) water)
    (= (position c2) couch-table) (= (color c2) green)
    (= (position c3) shelf-left) (= (color c3) blue) (= (content c3) orange-juice)
    (= (position g1) dining-table) (= (shape g1) cylinder)
    (= (position g2) shelf-right) (= (shape g2) balloon)
    (= (position g3) dining-table) (= (shape g3) beer-mug)
    (= (position g4) couch-table) (= (shape g4) white-wine-glass) (= (content g4) white-wine)
    (= (position g5) couch-table) (= (shape g5) balloon) (= (content g5) water)
    (= (position v1) dining-table) (= (color v1) white)
    (= (position v2) shelf-right) (= (color v2) green)
    (= (position v3) couch-table) (= (color v3) red)
    (= (position r1) v2) (= (color r1) red)
    (= (position r2) flowerbed) (= (color r2) white)
    (= (position t1) flowerbed) (= (color t1) yellow)
    (= (position t2) flowerbed) (= (color t2) red)
    (= (position s1) flowerbed) (= (color s1) yellow))
  (:goal (= (in-room omnirob) garden))
  (:metric minimize (total-cost)))
