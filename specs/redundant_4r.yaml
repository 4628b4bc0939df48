# A redundant planar arm (4R) holding an object rigidly: the redundancy subspace and the zero
# eigenvalue of R_ak.
#
# Links (metres) 1.0, 0.8, 0.6, 0.4 from the origin, joint angles 30, 40, -30, -50 deg (the last
# link at -10 deg); the gripper at the tip holds the object by a planar complete-constraint
# contact; the reference point p is 0.2 ahead of the gripper along the last link.
#
# What the numbers mean (q_a = 4, q_p = 0, t = 3, d = 3):
# - redundancy 1 (Gamma_a,r = ker J_a): four joints for three object freedoms; the self-motion
#   turns all four joints with the object standing still. dof 4 = 3 coordinated (x23: actuators
#   and object, there are no passive joints) + the self-motion.
# - kinematic (9) optimises the redundancy away (the minimum-norm joint rates): 3 eigenvalues =
#   eig(J J^T), J the 3x4 Jacobian of the object twist at p (the closed form in the test).
# - kinematic_active (R_ak) does not: the self-motion costs joint speed and moves nothing, a zero
#   eigenvalue whose principal joint direction is the self-motion (ker J).
# - one rigid contact: no internal force (G is 3x3 regular) and no structural one.
# Expected: kinematic 14.45, 1.014, 0.04936; kinematic_active the same and 0; the force indices
# the reciprocals 20.26, 0.9865, 0.06921.
name: redundant-4r
planar: true
angle_unit: deg
object:
  position: [2.190153, 1.533238]
limbs:
  - name: arm
    base: {position: [0, 0]}
    joints:
      - {name: q1, type: revolute, actuated: true, theta: 30, a: 1.0}
      - {name: q2, type: revolute, actuated: true, theta: 40, a: 0.8}
      - {name: q3, type: revolute, actuated: true, theta: -30, a: 0.6}
      - {name: q4, type: revolute, actuated: true, theta: -50, a: 0.4}
contacts:
  - {name: grip, limb: arm, type: complete}
