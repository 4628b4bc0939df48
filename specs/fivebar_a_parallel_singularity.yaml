# Five-bar of section 5, case a (j1 and j5 actuated), at a singularity of its actuated chain: the
# object j2-j3 and the link j3-j4 aligned ("parallel" or type-II singularity).
#
# Same links as fivebar_a.yaml (radians, lengths 1.092033, 1.307975 (the object), 1.215022,
# 1.362410, ground 2), both actuators turned on by 0.128 rad (theta1 = 0.715, theta5 = 2.527369)
# until j4 lies on the segment j2-j3: the chain j2-j3-j4 folds flat. The angles are given to
# 16 digits because the alignment must hold to round-off: rounded to 6 decimals the links miss it
# by ~1e-9 rad, and the tool then finds a regular configuration, reports a kinematic eigenvalue of
# ~1e16 and warns that the rank decision had a margin under 2 (`--tol 1e-7` then gives the singular
# dimensions): an exact singularity is an idealisation, and the margin is how close one is.
#
# What changes from fivebar_a (dof 2, coordinated 2, two kinematic eigenvalues):
# - indeterminacy 0 -> 1 (passive_object_indeterminate, x32): with j1 and j5 locked, j2 and j4
#   stand still, but j3 at the end of two aligned links can move across their line; the object
#   turns about j2 (to first order) with no actuator motion.
# - coordinated 2 -> 1 (dof stays 2): the actuators must keep |j2 j4| fixed to first order, so of
#   their two rates only one combination moves the linkage. One kinematic eigenvalue, the worst case
#   over the free turn; kinematic_passive (R_pk) gains an infinite eigenvalue, that turn.
# - equilibrium_internal 0 -> 1: a tension along the aligned links loads no passive joint and is
#   held by the actuators alone; those torques give no wrench: the zero active force eigenvalue.
#   structural stays 1 (the force along crank A), the passive force keeps one infinite eigenvalue.
# Expected: kinematic 0.8324 (the closed form in the test); active force 1.201 and 0; passive
# force 1.201 and one infinite (1.201 = 1 / 0.8324).
name: fivebar-a-parallel-singularity
planar: true
angle_unit: rad
object:
  position: [1.260962, 1.203066]
limbs:
  - name: A
    base: {position: [0, 0]}
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.715, a: 1.092033}
      - {name: j2, type: revolute, actuated: false, theta: 0.12528133362806726, a: 0}
  - name: B
    base: {position: [2, 0]}
    joints:
      - {name: j5, type: revolute, actuated: true, theta: 2.527368922491623, a: 1.362410}
      - {name: j4, type: revolute, actuated: false, theta: -1.687087588863556, a: 1.215022}
      - {name: j3, type: revolute, actuated: false, theta: 3.141592653589793, a: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, type: complete}
