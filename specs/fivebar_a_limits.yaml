# The five-bar of case a (fivebar_a.yaml) with actuator limits: velocity and force polytopes.
#
# Joints j1 and j5 (actuated) turn at most 1 rad/s and exert at most 2 N*m either way
# (`velocity_limit: 1`, `torque_limit: 2`); the passive joints have no actuator and no limit.
# What the numbers mean (q_a = 2, q_p = 3, d = 3; the ellipsoids are those of fivebar_a):
# - velocity polytope: the object twists (vx, vy, wz) the two actuators reach within their speed
#   limits: a parallelogram (4 vertices, area 11.34), 2-dimensional in the 3-dimensional twist space
#   because two actuators give two degrees of freedom; it holds no pure translation or rotation
#   about p (inscribed radii 0), and nothing is free with the actuators locked (no unbounded direction).
# - force polytope: the wrenches (fx, fy, mz) the actuators balance with the passive joints
#   unloaded: a parallelogram of area 5.643, unbounded along the one structural wrench (borne by the
#   linkage with no actuator torque); a force of 1.224 N or a moment of 0.8 N*m in any direction fits.
# Checked in tests/test_polytope.py: the support in random directions equals the linear program
# of the definition, and the polytopes contain the ellipsoids and lie within sqrt(2) times them.
name: fivebar-a-limits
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
      - {name: j2, type: revolute, actuated: false, theta: -0.444875, a: 0}
  - name: B
    base: {position: [2, 0, 0]}
    joints:
      - {name: j5, type: revolute, actuated: true, theta: 2.399493, a: 1.362410, velocity_limit: 1, torque_limit: 2}
      - {name: j4, type: revolute, actuated: false, theta: -2.506863, a: 1.215022}
      - {name: j3, type: revolute, actuated: false, theta: 3.391292, a: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, link: 3, type: complete}
