# Reporting scene (never used to tune a parameter): collision-free travel through two walls whose
# 1.5 m doors are offset by 2.1 m (a chicane), with a pillar between them, a crate near the start
# and a shelf at the goal the arm reaches beside. Same robot and format as collision_free.yaml.
name: chicane
robot: models/omnirob.urdf
world:
  bounds: {min: [-1.5, -3.0, 0], max: [8.0, 3.0, 2.5]}
  obstacles:
    # first wall at x = 2.0, door for y in [0.3, 1.8]
    - {name: wall_a_low, type: box, size: [0.2, 3.3, 2.0], pose: {xyz: [2.0, -1.35, 1.0], rpy: [0, 0, 0]}}
    - {name: wall_a_high, type: box, size: [0.2, 1.2, 2.0], pose: {xyz: [2.0, 2.4, 1.0], rpy: [0, 0, 0]}}
    # second wall at x = 4.6, door for y in [-1.8, -0.3]
    - {name: wall_b_low, type: box, size: [0.2, 1.2, 2.0], pose: {xyz: [4.6, -2.4, 1.0], rpy: [0, 0, 0]}}
    - {name: wall_b_high, type: box, size: [0.2, 3.3, 2.0], pose: {xyz: [4.6, 1.35, 1.0], rpy: [0, 0, 0]}}
    - {name: pillar, type: cylinder, radius: 0.12, length: 2.0, pose: {xyz: [3.3, 0.0, 1.0], rpy: [0, 0, 0]}}
    - {name: crate, type: box, size: [0.5, 0.5, 0.6], pose: {xyz: [0.9, -1.4, 0.3], rpy: [0, 0, 0.3]}}
    # a shelf beside the goal, its top at 1.1 m
    - {name: shelf, type: box, size: [0.5, 1.0, 1.1], pose: {xyz: [6.9, 1.2, 0.55], rpy: [0, 0, 0]}}
task:
  ee_link: tcp
  start: {config: [0, 0.8, 0, 0, 0.5, 0, -1.2, 0, 0.6, 0]}
  goal: {config: [6.6, -0.2, 0.0, 0.8, 1.0, 0.0, -1.0, 0.0, 0.9, 0.0]}
