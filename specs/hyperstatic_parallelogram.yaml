# A hyperstatic closed chain, reported as such: a parallelogram linkage with a third, redundant
# crank (the classic overconstrained linkage of locomotive coupling rods).
#
# Three equal cranks of 0.8 m (metres, degrees) from ground pivots at x = 0, 1.0 and 2.5, all at
# 60 deg, pinned to one coupler bar (the object) by planar revolute joint-contacts; crank 1 is
# actuated, cranks 2 and 3 passive; p on the coupler at the second pin.
#
# Any two cranks already make a parallelogram with one motion: the coupler translates on a circle
# without turning. The third crank moves along with it (kinematically it changes nothing) but it
# closes a second loop, which statics cannot resolve.
# What the numbers mean (q_a = 1, q_p = 2, t = 6, d = 3):
# - dof 1 = coordinated 1 (x22): rows 6 = columns 6, yet one motion, because the three pin
#   constraints are dependent in this geometry.
# - hyperstatic 1: a set of crank forces (tension in some, compression in others, along the
#   parallel cranks) with no net wrench on the coupler and no torque at any joint: a self-stress.
#   Its size depends on the cranks' elasticity and on manufacturing error (a crank a little too
#   long preloads the linkage, or jams it). The tool warns and leaves it out of the force indices;
#   it is also counted in internal_forces 3, equilibrium_internal 1 and structural 3.
# - structural 3 - hyperstatic 1 = 2 infinite passive force eigenvalues: a force along the cranks
#   and a moment on the coupler are resisted by the structure alone.
# Expected: kinematic 0.64 = L^2 (the coupler moves at L w1 at every point); active and passive
# force 1.5625 = 1 / L^2. Without the third crank: the same numbers, hyperstatic 0 (the test).
name: hyperstatic-parallelogram
planar: true
angle_unit: deg
object:
  position: [1.4, 0.69282]
limbs:
  - name: crank1
    base: {position: [0, 0]}
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 60, a: 0.8}
  - name: crank2
    base: {position: [1.0, 0]}
    joints:
      - {name: j2, type: revolute, actuated: false, theta: 60, a: 0.8}
  - name: crank3
    base: {position: [2.5, 0]}
    joints:
      - {name: j3, type: revolute, actuated: false, theta: 60, a: 0.8}
contacts:
  - {name: pin1, limb: crank1, type: revolute}
  - {name: pin2, limb: crank2, type: revolute}
  - {name: pin3, limb: crank3, type: revolute}
