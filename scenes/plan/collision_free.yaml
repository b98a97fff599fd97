# Collision-free travel between two configurations through a cluttered room (seed Section 5.5.1).
name: collision_free
robot: models/omnirob.urdf
world:
  bounds: {min: [-1.5, -2.5, 0], max: [7.0, 2.5, 2.5]}
  obstacles:
    # a wall across the room with a 1.5 m wide door
    - {name: wall_left, type: box, size: [0.2, 1.75, 2.0], pose: {xyz: [2.5, 1.625, 1.0], rpy: [0, 0, 0]}}
    - {name: wall_right, type: box, size: [0.2, 1.75, 2.0], pose: {xyz: [2.5, -1.625, 1.0], rpy: [0, 0, 0]}}
    # clutter before and after the door
    - {name: pillar_a, type: cylinder, radius: 0.15, length: 2.0, pose: {xyz: [1.2, -0.9, 1.0], rpy: [0, 0, 0]}}
    - {name: pillar_b, type: cylinder, radius: 0.15, length: 2.0, pose: {xyz: [4.0, 1.0, 1.0], rpy: [0, 0, 0]}}
    - {name: crate, type: box, size: [0.6, 0.6, 0.5], pose: {xyz: [3.8, -1.2, 0.25], rpy: [0, 0, 0.4]}}
    - {name: ball, type: sphere, radius: 0.3, pose: {xyz: [1.0, 1.6, 0.3], rpy: [0, 0, 0]}}
    # a table at the goal the arm reaches over
    - {name: table, type: box, size: [0.8, 0.6, 0.75], pose: {xyz: [5.6, 1.35, 0.375], rpy: [0, 0, 0]}}
task:
  ee_link: tcp
  start: {config: [0, 0, 0, 0, 0.5, 0, -1.2, 0, 0.6, 0]}
  goal: {config: [5.6, 0.2, 0.0, 0.3, 1.0, 0.0, -1.0, 0.0, 0.9, 0.0]}
