# Transport of liquids (seed Section 5.5.2): carry an upright glass out of a narrow shelf
# compartment, under a ceiling joist and through a narrow gate. The tcp y axis is vertical at the
# start, so roll and yaw (about the horizontal task axes) keep the glass upright within 10 deg.
name: liquid_transport
robot: models/omnirob.urdf
world:
  bounds: {min: [-1.5, -2.0, 0], max: [6.5, 2.5, 2.5]}
  obstacles:
    # shelf compartment around the glass, open towards the robot: boards, sides, back
    - {name: shelf_bottom, type: box, size: [0.4, 0.42, 0.02], pose: {xyz: [0.42, 1.14, 0.83], rpy: [0, 0, 0]}}
    - {name: shelf_top, type: box, size: [0.4, 0.42, 0.02], pose: {xyz: [0.42, 1.14, 1.07], rpy: [0, 0, 0]}}
    - {name: shelf_side_a, type: box, size: [0.02, 0.42, 0.26], pose: {xyz: [0.23, 1.14, 0.95], rpy: [0, 0, 0]}}
    - {name: shelf_side_b, type: box, size: [0.02, 0.42, 0.26], pose: {xyz: [0.61, 1.14, 0.95], rpy: [0, 0, 0]}}
    - {name: shelf_back, type: box, size: [0.4, 0.02, 0.26], pose: {xyz: [0.42, 1.36, 0.95], rpy: [0, 0, 0]}}
    # ceiling joist across the way (underside at 1.28 m: the elbow has to come down)
    - {name: joist, type: box, size: [0.2, 4.0, 0.2], pose: {xyz: [1.8, 0.5, 1.38], rpy: [0, 0, 0]}}
    # narrow gate, 1.5 m wide and 1.4 m high (the author's tunnel)
    - {name: gate_left, type: box, size: [0.3, 1.5, 2.0], pose: {xyz: [3.5, 1.75, 1.0], rpy: [0, 0, 0]}}
    - {name: gate_right, type: box, size: [0.3, 1.5, 2.0], pose: {xyz: [3.5, -1.25, 1.0], rpy: [0, 0, 0]}}
    - {name: gate_lintel, type: box, size: [0.3, 1.5, 0.6], pose: {xyz: [3.5, 0.25, 1.7], rpy: [0, 0, 0]}}
attached:
  # 0.08 x 0.08 x 0.12 m glass held upright (axis along the tcp y axis)
  - {name: glass, link: tcp, type: cylinder, radius: 0.04, length: 0.12, pose: {xyz: [0, 0, 0.05], rpy: [1.5707963, 0, 0]}}
task:
  ee_link: tcp
  start: {config: [0, 0, 0, 0, 0.8, 0, -1.6, 0, -0.8, 1.5707963]}
  goal: {config: [5.0, 0.0, 0.0, 0, 0.8, 0, -1.6, 0, -0.8, 1.5707963]}
  constraint:
    frame: start
    t_cc: [0, 0, 0, 1, 0, 1]
    bounds: [[0, 0], [0, 0], [0, 0], [-0.1745, 0.1745], [0, 0], [-0.1745, 0.1745]]
