# A planar two-finger grasp with frictionless point contacts: kinematic indeterminacy, and the
# infinite eigenvalues of R_pk.
#
# Two 2R fingers (links 0.25 and 0.20 m, all joints actuated), mirror images, from (-0.3, 0) at
# 75, -45 deg and from (0.3, 0) at 105, 45 deg, press a box 0.124 m wide from both sides: the
# fingertips touch its side faces at (-0.062, 0.3415) and (0.062, 0.3415), normals +-x (world
# frame), p at the box centre between them: the two normals lie on one line (antipodal).
#
# What the numbers mean (q_a = 4, q_p = 0, t = 2, d = 3):
# - object_free 2 = indeterminacy 2: with both fingers locked the box can still slide along the
#   faces (y) and spin about the contact line's midpoint; frictionless points only stop motion
#   along their common normal. kinematic_passive (R_pk) has these as its 2 infinite eigenvalues.
# - redundancy 2: each fingertip can slide along its face with the box still: the 2 zero
#   eigenvalues of kinematic_active (R_ak).
# - coordinated 1 (x23): the fingers push the box sideways, together.
# - internal_forces 1 = equilibrium_internal: the squeeze, fingers pushing against each other
#   through the box (the zero active force eigenvalue). No y force or moment can be resisted at all:
#   the passive force index has one eigenvalue and no infinite one. The grasp does not hold.
# Expected: kinematic 0.0633 = 1 / (1/|a_L|^2 + 1/|a_R|^2), a_i = J_i^T n_i the normal-speed gains
# of the fingers (the test); kinematic_passive 0.0633 and two infinite; kinematic_active 0.0633,
# 0, 0; active force 15.80 and 0; passive force 15.80 (= 1 / 0.0633).
name: two-finger-frictionless
planar: true
angle_unit: deg
object:
  position: [0, 0.341481]
limbs:
  - name: left
    base: {position: [-0.3, 0]}
    joints:
      - {name: l1, type: revolute, actuated: true, theta: 75, a: 0.25}
      - {name: l2, type: revolute, actuated: true, theta: -45, a: 0.2}
  - name: right
    base: {position: [0.3, 0]}
    joints:
      - {name: r1, type: revolute, actuated: true, theta: 105, a: 0.25}
      - {name: r2, type: revolute, actuated: true, theta: 45, a: 0.2}
contacts:
  - {name: cL, limb: left, type: point, normal: [1, 0], frame: world}
  - {name: cR, limb: right, type: point, normal: [-1, 0], frame: world}
