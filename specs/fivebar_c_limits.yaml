# The five-bar of case c (fivebar_c.yaml: all five joints actuated) with actuator limits.
#
# Every joint turns at most 1 rad/s and exerts at most 2 N*m either way.
# What the numbers mean (q_a = 5, q_p = 0, d = 3):
# - velocity polytope: the five rates are coupled by the closure (rank 2 of 5), so the box of
#   limits is cut down to the rates that keep the chain closed: a hexagon (6 vertices, area 2.134),
#   smaller than case a's, since every joint must stay within its limit.
# - force polytope: 10 vertices, area 136.2, unbounded along the structural wrench: five
#   actuators share the load (a force of 6.745 N or a moment of 5.099 N*m fits in every direction).
name: fivebar-c-limits
planar: true
angle_unit: rad
object:
  position: [1.556485, 0.697793, 0]
limbs:
  - name: A
    base: {position: [0, 0, 0]}
    convention: standard
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.587204, a: 1.092033, velocity_limit: 1, torque_limit: 2}
      - {name: j2, type: revolute, actuated: true, theta: -0.444875, a: 0, velocity_limit: 1, torque_limit: 2}
  - name: B
    base: {position: [2, 0, 0]}
    joints:
      - {name: j5, type: revolute, actuated: true, theta: 2.399493, a: 1.362410, velocity_limit: 1, torque_limit: 2}
      - {name: j4, type: revolute, actuated: true, theta: -2.506863, a: 1.215022, velocity_limit: 1, torque_limit: 2}
      - {name: j3, type: revolute, actuated: true, theta: 3.391292, a: 0, velocity_limit: 1, torque_limit: 2}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, link: 3, type: complete}
