# Gough-Stewart platform (6-6), in the form of the paper's section 2: six legs, each a spherical
# joint at the base made of three passive revolute joints with intersecting axes, an actuated
# prismatic joint along the leg, and a spherical joint-contact with the platform (the object).
# (The paper calls the platform contact "hard-finger"; in 3D both pass I3 and no moment.)
#
# Geometry (metres, degrees): base joints on a circle of radius 1 at +-15 deg about 0, 120, 240
# deg; platform joints on a circle of radius 0.6 at +-15 deg about 60, 180, 300 deg; platform
# centre p = (0, 0, 1), not rotated: the three-fold symmetric home pose, every leg 1.149247 long.
# Each leg's base frame sits at its base joint, axes along the world's: the first revolute turns
# about the vertical by the leg's azimuth (alpha -90), the second tilts it by its polar angle
# 29.5257 deg (alpha 90), the third spins the leg about its own axis, then the prismatic joint.
#
# What the numbers mean (q_a = 6, q_p = 18, t = 18, d = 6):
# - passive_free 6 = indeterminacy 6: with the actuators and the platform locked every leg can
#   still spin about its own axis, between its two spherical joints: the passive redundancy the
#   paper mentions (Gamma_p,r). Nothing else moves: no object motion with the actuators locked.
# - dof 12 = 6 platform motions + 6 spins; coordinated 6, all of them x22 (a platform motion needs
#   the legs to extend and the base joints to turn).
# - internal_forces 12 = 18 - 6, but equilibrium_internal 0 and structural 0: in equilibrium each
#   leg carries only an axial force (T = ker J_p^T has dimension 6), and the six leg forces map
#   one to one to platform wrenches.
# Expected: kinematic eigenvalues = eig((J^T J)^-1), J the legs' inverse Jacobian with rows
# [n_i^T, ((a_i - p) x n_i)^T] (the test): 2.452 (twice), 2.446 (yaw), 0.8784 (twice), 0.2201
# (heave, = 1 / (6 cos^2 29.53 deg): all legs extend together); the force indices are eig(J^T J),
# the reciprocals: 4.543, 1.138 (twice), 0.4089, 0.4079 (twice). The pairs are the three-fold
# symmetry. Identity weights mix units: u = [v (m/s); w (rad/s)] per m/s of leg speed.
name: stewart
angle_unit: deg
object:
  position: [0, 0, 1.0]
limbs:
  - name: leg1
    base: {position: [0.965926, -0.258819, 0]}
    joints:
      - {name: s1a, type: revolute, actuated: false, theta: -163.0152, alpha: -90}
      - {name: s1b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s1c, type: revolute, actuated: false, theta: 0}
      - {name: l1, type: prismatic, actuated: true, d: 1.149247}
  - name: leg2
    base: {position: [0.965926, 0.258819, 0]}
    joints:
      - {name: s2a, type: revolute, actuated: false, theta: 163.0152, alpha: -90}
      - {name: s2b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s2c, type: revolute, actuated: false, theta: 0}
      - {name: l2, type: prismatic, actuated: true, d: 1.149247}
  - name: leg3
    base: {position: [-0.258819, 0.965926, 0]}
    joints:
      - {name: s3a, type: revolute, actuated: false, theta: -43.0152, alpha: -90}
      - {name: s3b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s3c, type: revolute, actuated: false, theta: 0}
      - {name: l3, type: prismatic, actuated: true, d: 1.149247}
  - name: leg4
    base: {position: [-0.707107, 0.707107, 0]}
    joints:
      - {name: s4a, type: revolute, actuated: false, theta: -76.9848, alpha: -90}
      - {name: s4b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s4c, type: revolute, actuated: false, theta: 0}
      - {name: l4, type: prismatic, actuated: true, d: 1.149247}
  - name: leg5
    base: {position: [-0.707107, -0.707107, 0]}
    joints:
      - {name: s5a, type: revolute, actuated: false, theta: 76.9848, alpha: -90}
      - {name: s5b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s5c, type: revolute, actuated: false, theta: 0}
      - {name: l5, type: prismatic, actuated: true, d: 1.149247}
  - name: leg6
    base: {position: [-0.258819, -0.965926, 0]}
    joints:
      - {name: s6a, type: revolute, actuated: false, theta: 43.0152, alpha: -90}
      - {name: s6b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s6c, type: revolute, actuated: false, theta: 0}
      - {name: l6, type: prismatic, actuated: true, d: 1.149247}
contacts:
  - {name: c1, limb: leg1, type: spherical}
  - {name: c2, limb: leg2, type: spherical}
  - {name: c3, limb: leg3, type: spherical}
  - {name: c4, limb: leg4, type: spherical}
  - {name: c5, limb: leg5, type: spherical}
  - {name: c6, limb: leg6, type: spherical}
