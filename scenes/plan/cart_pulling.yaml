# Pulling a cart out of a parking bay and into another (seed Section 5.5.3). The tcp x axis is
# vertical at the start: x (height) within 3 cm, pitch (turning about the handle) within 30 deg,
# yaw within 5 deg; the cart may turn about the vertical (roll) and move in the plane.
name: cart_pulling
robot: models/omnirob.urdf
world:
  bounds: {min: [-1.5, -2.0, 0], max: [6.0, 3.0, 2.0]}
  obstacles:
    # parking bay of the cart: two side walls and a back wall (cart 0.4 m wide in a 0.6 m bay)
    - {name: bay1_left, type: box, size: [0.1, 0.9, 0.5], pose: {xyz: [0.07, 1.45, 0.25], rpy: [0, 0, 0]}}
    - {name: bay1_right, type: box, size: [0.1, 0.9, 0.5], pose: {xyz: [0.77, 1.45, 0.25], rpy: [0, 0, 0]}}
    - {name: bay1_back, type: box, size: [0.8, 0.1, 0.5], pose: {xyz: [0.42, 1.95, 0.25], rpy: [0, 0, 0]}}
    # the target bay
    - {name: bay2_left, type: box, size: [0.1, 0.9, 0.5], pose: {xyz: [3.57, 1.45, 0.25], rpy: [0, 0, 0]}}
    - {name: bay2_right, type: box, size: [0.1, 0.9, 0.5], pose: {xyz: [4.27, 1.45, 0.25], rpy: [0, 0, 0]}}
    - {name: bay2_back, type: box, size: [0.8, 0.1, 0.5], pose: {xyz: [3.92, 1.95, 0.25], rpy: [0, 0, 0]}}
    # a pillar between the bays
    - {name: pillar, type: cylinder, radius: 0.15, length: 2.0, pose: {xyz: [2.2, 1.3, 1.0], rpy: [0, 0, 0]}}
attached:
  # the author's cart box 0.4 x 0.5 x 0.7 m hanging below and beyond the handle (tcp frame: x up)
  - {name: cart, link: tcp, type: box, size: [0.7, 0.4, 0.5], pose: {xyz: [-0.55, 0, 0.3], rpy: [0, 0, 0]}}
task:
  ee_link: tcp
  start: {config: [0, 0, 0, 0, 0.8, 0, -1.6, 0, -0.8, 0]}
  goal: {ee_pose: {xyz: [3.92, 0.957, 0.941], rpy: [3.14159265, -1.54159, 1.5707963]}}
  constraint:
    frame: start
    t_cc: [1, 0, 0, 0, 1, 1]
    bounds: [[-0.03, 0.03], [0, 0], [0, 0], [0, 0], [-0.5236, 0.5236], [-0.0873, 0.0873]]
