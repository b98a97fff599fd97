# The seed's domestic setting (Section 6.6.4, Fig. 6.9): kitchen, living room, pantry, bathroom
# and garden on a 20 m x 20 m map. Object names, types and attributes are those of
# scenes/assist/domestic-s*.pddl, so this file can seed the knowledge base as well.
# Frames: x east, y north, z up, floor at z = 0; poses are [x, y, yaw] in m and rad.
name: apartment
bounds: {min: [0, 0], max: [20, 20]}

rooms:
  - {name: garden, polygon: [[0, 0], [20, 0], [20, 8], [0, 8]]}
  - {name: kitchen, polygon: [[0, 8], [7, 8], [7, 14], [0, 14]]}
  - {name: living-room, polygon: [[7, 8], [20, 8], [20, 14], [14, 14], [14, 20], [6, 20], [6, 14], [7, 14]]}
  - {name: pantry, polygon: [[0, 14], [6, 14], [6, 20], [0, 20]]}
  - {name: bathroom, polygon: [[14, 14], [20, 14], [20, 20], [14, 20]]}

# Wall segments end at the door openings: a segment ends width/2 + thickness/2 from the door centre
# (a wall box extends thickness/2 beyond its end points), so the clear width is the door's width.
walls:
  # garden fence
  - {name: fence-south, from: [0.1, 0.1], to: [19.9, 0.1], thickness: 0.1, height: 1.0}
  - {name: fence-west, from: [0.1, 0.1], to: [0.1, 8], thickness: 0.1, height: 1.0}
  - {name: fence-east, from: [19.9, 0.1], to: [19.9, 8], thickness: 0.1, height: 1.0}
  # house outline
  - {name: house-west, from: [0.1, 8], to: [0.1, 19.9], thickness: 0.15}
  - {name: house-east, from: [19.9, 8], to: [19.9, 19.9], thickness: 0.15}
  - {name: house-north, from: [0.1, 19.9], to: [19.9, 19.9], thickness: 0.15}
  - {name: house-south-1, from: [0.1, 8], to: [2.825, 8], thickness: 0.15}
  - {name: house-south-2, from: [4.175, 8], to: [12.125, 8], thickness: 0.15}
  - {name: house-south-3, from: [13.875, 8], to: [19.9, 8], thickness: 0.15}
  # inner walls
  - {name: kitchen-east-1, from: [7, 8], to: [7, 10.325], thickness: 0.15}
  - {name: kitchen-east-2, from: [7, 11.675], to: [7, 14], thickness: 0.15}
  - {name: kitchen-north, from: [0.1, 14], to: [7, 14], thickness: 0.15}
  - {name: pantry-east-1, from: [6, 14], to: [6, 16.325], thickness: 0.15}
  - {name: pantry-east-2, from: [6, 17.675], to: [6, 19.9], thickness: 0.15}
  - {name: bathroom-west-1, from: [14, 14], to: [14, 16.325], thickness: 0.15}
  - {name: bathroom-west-2, from: [14, 17.675], to: [14, 19.9], thickness: 0.15}
  - {name: bathroom-south, from: [14, 14], to: [19.9, 14], thickness: 0.15}

doors:
  - {name: kitchen-garden-door, between: [kitchen, garden], center: [3.5, 8], yaw: 0, width: 1.2}
  - {name: terrace-door, between: [living-room, garden], center: [13, 8], yaw: 0, width: 1.6}
  - {name: kitchen-door, between: [kitchen, living-room], center: [7, 11], yaw: 1.5707963, width: 1.2}
  - {name: pantry-door, between: [pantry, living-room], center: [6, 17], yaw: 1.5707963, width: 1.2}
  - {name: bathroom-door, between: [bathroom, living-room], center: [14, 17], yaw: 1.5707963, width: 1.2}

# Furniture frames sit on the floor at the footprint centre, x towards the front.
furniture:
  - {name: dining-table, type: table, room: kitchen, pose: [3.5, 11, 0], size: [1.6, 0.9, 0.75]}
  - {name: couch-table, type: table, room: living-room, pose: [11, 11.5, 0], size: [1.2, 0.6, 0.45]}
  - {name: couch, type: couch, room: living-room, pose: [11, 13.3, -1.5707963], size: [0.8, 2.2, 0.8]}
  # the two shelves of Fig. 6.7, open towards the room (x), boards at 0.4, 0.8 and 1.2 m
  - {name: shelf-left, type: shelf, room: pantry, pose: [0.45, 16, 0], size: [0.4, 1.0, 1.6], boards: [0.4, 0.8, 1.2]}
  - {name: shelf-right, type: shelf, room: pantry, pose: [0.45, 18.3, 0], size: [0.4, 1.0, 1.6], boards: [0.4, 0.8, 1.2]}
  - {name: bathroom-shelf, type: shelf, room: bathroom, pose: [19.55, 17.5, 3.1415927], size: [0.4, 0.8, 1.6], boards: [0.4, 0.8, 1.2]}
  - {name: flowerbed, type: flowerbed, room: garden, pose: [5, 3, 0], size: [3.0, 1.0, 0.3]}

persons:
  - {name: me, room: living-room, pose: [10.2, 12.75, -1.5707963], seated: true}
  - {name: friend, room: garden, pose: [12, 4, -1.5707963], seated: false}

robot:
  name: omnirob
  urdf: models/omnirob.urdf
  room: kitchen
  pose: [5.5, 12.6, 0]
  # arm folded over the base while driving (lwr_joint_1 .. lwr_joint_7)
  travel_pose: [0, -0.3, 0, 1.9, 0, -1.2, 0]

noise:
  velocity: 0.03
  slip: 0.02
  localisation_xy: 0.003
  localisation_theta: 0.003
  localisation_tau: 0.5
  seed: 1

# Geometry: cylinders (radius, length) centred on the object; z follows from the support surface.
objects:
  # dining table (kitchen)
  - {name: b1, type: bottle, on: dining-table, xy: [3.0, 10.8], content: water, fill: 0.9, geometry: {type: cylinder, radius: 0.04, length: 0.28}}
  - {name: b4, type: bottle, on: dining-table, xy: [3.0, 11.2], content: apple-juice, fill: 0.7, geometry: {type: cylinder, radius: 0.04, length: 0.28}}
  - {name: c1, type: cup, on: dining-table, xy: [3.4, 10.8], color: red, content: water, fill: 0.6, geometry: {type: cylinder, radius: 0.04, length: 0.1}}
  - {name: g1, type: glass, on: dining-table, xy: [3.8, 10.8], shape: cylinder, geometry: {type: cylinder, radius: 0.035, length: 0.12}}
  - {name: g3, type: glass, on: dining-table, xy: [3.8, 11.2], shape: beer-mug, geometry: {type: cylinder, radius: 0.045, length: 0.15}}
  - {name: v1, type: vase, on: dining-table, xy: [4.1, 11.0], color: white, geometry: {type: cylinder, radius: 0.06, length: 0.25}}
  # couch table (living room)
  - {name: b5, type: bottle, on: couch-table, xy: [10.55, 11.5], content: lemonade, fill: 0.8, geometry: {type: cylinder, radius: 0.04, length: 0.28}}
  - {name: c2, type: cup, on: couch-table, xy: [10.85, 11.35], color: green, geometry: {type: cylinder, radius: 0.04, length: 0.1}}
  - {name: g4, type: glass, on: couch-table, xy: [11.1, 11.65], shape: white-wine-glass, content: white-wine, fill: 0.5, geometry: {type: cylinder, radius: 0.035, length: 0.18}}
  - {name: g5, type: glass, on: couch-table, xy: [11.4, 11.35], shape: balloon, content: water, fill: 0.5, geometry: {type: cylinder, radius: 0.045, length: 0.17}}
  - {name: v3, type: vase, on: couch-table, xy: [11.45, 11.65], color: red, geometry: {type: cylinder, radius: 0.06, length: 0.25}}
  # shelves (pantry)
  - {name: b3, type: bottle, on: shelf-left, surface: board2, xy: [0.5, 15.8], content: beer, fill: 0.9, geometry: {type: cylinder, radius: 0.04, length: 0.28}}
  - {name: c3, type: cup, on: shelf-left, surface: board2, xy: [0.5, 16.2], color: blue, content: orange-juice, fill: 0.6, geometry: {type: cylinder, radius: 0.04, length: 0.1}}
  - {name: b2, type: bottle, on: shelf-right, surface: board2, xy: [0.5, 18.0], content: red-wine, fill: 0.9, geometry: {type: cylinder, radius: 0.04, length: 0.3}}
  - {name: g2, type: glass, on: shelf-right, surface: board2, xy: [0.5, 18.3], shape: balloon, geometry: {type: cylinder, radius: 0.045, length: 0.17}}
  - {name: v2, type: vase, on: shelf-right, surface: board2, xy: [0.5, 18.6], color: green, geometry: {type: cylinder, radius: 0.06, length: 0.25}}
  - {name: r1, type: rose, on: v2, color: red, geometry: {type: cylinder, radius: 0.03, length: 0.4}}
  # flowerbed (garden)
  - {name: r2, type: rose, on: flowerbed, xy: [4.0, 3.0], color: white, geometry: {type: cylinder, radius: 0.03, length: 0.4}}
  - {name: t1, type: tulip, on: flowerbed, xy: [4.6, 3.0], color: yellow, geometry: {type: cylinder, radius: 0.03, length: 0.35}}
  - {name: t2, type: tulip, on: flowerbed, xy: [5.2, 3.0], color: red, geometry: {type: cylinder, radius: 0.03, length: 0.35}}
  - {name: s1, type: sunflower, on: flowerbed, xy: [5.8, 3.0], color: yellow, geometry: {type: cylinder, radius: 0.05, length: 0.6}}
