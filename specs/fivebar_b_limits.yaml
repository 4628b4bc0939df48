# The five-bar of case b (fivebar_b.yaml: the inner joints j2 and j4 actuated) with actuator limits.
#
# j2 and j4 turn at most 1 rad/s and exert at most 2 N*m either way.
# What the numbers mean (q_a = 2, q_p = 3, d = 3):
# - velocity polytope: a parallelogram of area 2.817 (against 11.34 for case a): the inner joints
#   move the object more slowly, as the kinematic eigenvalues 1.55 and 0.32 say.
# - force polytope: a parallelogram of area 22.72, unbounded along the structural wrench; a force
#   of 1.889 N or a moment of 3.222 N*m fits in every direction: the inner joints push harder.
name: fivebar-b-limits
planar: true
angle_unit: rad
object:
  position: [1.556485, 0.697793, 0]
limbs:
  - name: A
    base: {position: [0, 0, 0]}
    convention: standard
    joints:
      - {name: j1, type: revolute, actuated: false, theta: 0.587204, a: 1.092033}
      - {name: j2, type: revolute, actuated: true, theta: -0.444875, a: 0, velocity_limit: 1, torque_limit: 2}
  - name: B
    base: {position: [2, 0, 0]}
    joints:
      - {name: j5, type: revolute, actuated: false, theta: 2.399493, a: 1.362410}
      - {name: j4, type: revolute, actuated: true, theta: -2.506863, a: 1.215022, velocity_limit: 1, torque_limit: 2}
      - {name: j3, type: revolute, actuated: false, theta: 3.391292, a: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, link: 3, type: complete}
