# The seed's experimental room (Fig. 6.7): two shelves and a table the robot manipulates at, and
# the seat of the user who selects goals through the BCI. 6 m x 5 m. The room is called
# living-room: rooms are constants of the domestic domain, so the knowledge base knows it.
name: lab
bounds: {min: [0, 0], max: [6, 5]}

rooms:
  - {name: living-room, polygon: [[0, 0], [6, 0], [6, 5], [0, 5]]}

walls:
  - {name: wall-south, from: [0.1, 0.1], to: [5.9, 0.1], thickness: 0.15}
  - {name: wall-north, from: [0.1, 4.9], to: [5.9, 4.9], thickness: 0.15}
  - {name: wall-west, from: [0.1, 0.1], to: [0.1, 4.9], thickness: 0.15}
  - {name: wall-east, from: [5.9, 0.1], to: [5.9, 4.9], thickness: 0.15}

furniture:
  - {name: shelf-left, type: shelf, room: living-room, pose: [0.45, 1.3, 0], size: [0.4, 1.0, 1.6], boards: [0.4, 0.8, 1.2]}
  - {name: shelf-right, type: shelf, room: living-room, pose: [0.45, 3.7, 0], size: [0.4, 1.0, 1.6], boards: [0.4, 0.8, 1.2]}
  - {name: table, type: table, room: living-room, pose: [3.2, 4.3, -1.5707963], size: [0.8, 1.4, 0.75]}
  - {name: seat, type: seat, room: living-room, pose: [5.2, 2.5, 3.1415927], size: [0.7, 0.7, 0.5]}

persons:
  - {name: me, room: living-room, pose: [5.2, 2.5, 3.1415927], seated: true}

robot:
  name: omnirob
  urdf: models/omnirob.urdf
  room: living-room
  pose: [2.5, 1.5, 0]
  travel_pose: [0, -0.3, 0, 1.9, 0, -1.2, 0]

noise: {velocity: 0.03, slip: 0.02, localisation_xy: 0.003, localisation_theta: 0.003, localisation_tau: 0.5, seed: 1}

# Objects stand within reach of the arm from a free base pose in front of their furniture (within
# about 15 cm of its front edge): c2 in the middle of the 0.8 m deep table could not be grasped.
objects:
  - {name: b1, type: bottle, on: shelf-left, surface: board2, xy: [0.5, 1.1], content: water, fill: 0.9, geometry: {type: cylinder, radius: 0.04, length: 0.28}}
  - {name: c1, type: cup, on: shelf-left, surface: board2, xy: [0.5, 1.5], color: red, geometry: {type: cylinder, radius: 0.04, length: 0.1}}
  - {name: g1, type: glass, on: shelf-right, surface: board2, xy: [0.5, 3.7], shape: cylinder, geometry: {type: cylinder, radius: 0.035, length: 0.12}}
  - {name: c2, type: cup, on: table, xy: [3.0, 4.05], color: blue, geometry: {type: cylinder, radius: 0.04, length: 0.1}}
