# A spatial three-finger grasp with soft-finger contacts and a passive distal joint on each finger,
# with weights that make the twist and wrench norms physical.
#
# A ball of radius about 3.9 cm, p at its centre (0, 0, 0.08) (metres, degrees). Three fingers
# from a circle of radius 9 cm at 90, 210, 330 deg, each: an abduction joint about the vertical
# (alpha 90 makes the next axes horizontal), actuated MCP and PIP flexion joints (links 5 and 4 cm)
# and a passive DIP flexion joint (3 cm), an underactuated finger whose last phalanx conforms to
# the object. Each finger's plane is turned 25 deg off the ball centre, so the contact normals
# (world frame, towards the centre) leave the flexion planes. A soft finger passes the three force
# components and the torsional moment about its normal: 4 rows a contact.
#
# Weights: u = [v (m/s); w (rad/s)] and w = [f (N); m (N m)] mix units. Wu = diag(1, 1, 1, L^2,
# L^2, L^2) with L = 0.04 m (about the ball radius) makes |u|^2 = |v|^2 + (L |w|)^2: speeds of
# the ball's surface, in (m/s)^2. Ww = Wu^-1 = diag(1, 1, 1, 1/L^2, ...) makes |w|^2 = |f|^2 +
# (|m| / L)^2: a moment counted as the force at the surface that makes it, in N^2. Wq = Wtau = I
# (all joints revolute). With Ww = Wu^-1 and Wtau = Wq^-1 the force eigenvalues are the
# reciprocals of the kinematic ones (section 4.3).
#
# What the numbers mean (q_a = 9, q_p = 3, t = 12, d = 6):
# - dof 6 = coordinated 6, no redundancy, no indeterminacy: each finger's four joints are fixed by
#   its four contact rows, and the hand moves the ball in all six directions. Three of the motions
#   remain with the distal joints locked (x23 = 3 = 9 + 6 - 12), three need them (x22 = 3).
# - internal_forces 6 = 12 - 6; equilibrium_internal 3: squeezes that exert no wrench and leave
#   the passive distal joints balanced (the 3 zero active force eigenvalues). structural 0.
# Expected (kinematic in (m/s)^2 per (rad/s)^2; per-finger inverse closed form in the test):
# 0.002903 (mostly a spin about the vertical), 0.002666 (twice), 6.205e-05 (twice), 3.963e-05
# (mostly a vertical lift); force eigenvalues (N^2 per (N m)^2) 25230, 16117 (twice), 375.1
# (twice), 344.5, and three zeros for the active index. The pairs are the three-fold symmetry.
name: three-finger-soft
angle_unit: deg
object:
  position: [0, 0, 0.08]
limbs:
  - name: f1
    base: {position: [0, 0.09, 0]}
    joints:
      - {name: f1_abd, type: revolute, actuated: true, theta: -65, alpha: 90}
      - {name: f1_mcp, type: revolute, actuated: true, theta: 70, a: 0.05}
      - {name: f1_pip, type: revolute, actuated: true, theta: -30, a: 0.04}
      - {name: f1_dip, type: revolute, actuated: false, theta: -20, a: 0.03}
  - name: f2
    base: {position: [-0.0779423, -0.045, 0]}
    joints:
      - {name: f2_abd, type: revolute, actuated: true, theta: 55, alpha: 90}
      - {name: f2_mcp, type: revolute, actuated: true, theta: 70, a: 0.05}
      - {name: f2_pip, type: revolute, actuated: true, theta: -30, a: 0.04}
      - {name: f2_dip, type: revolute, actuated: false, theta: -20, a: 0.03}
  - name: f3
    base: {position: [0.0779423, -0.045, 0]}
    joints:
      - {name: f3_abd, type: revolute, actuated: true, theta: 175, alpha: 90}
      - {name: f3_mcp, type: revolute, actuated: true, theta: 70, a: 0.05}
      - {name: f3_pip, type: revolute, actuated: true, theta: -30, a: 0.04}
      - {name: f3_dip, type: revolute, actuated: false, theta: -20, a: 0.03}
contacts:
  - {name: c1, limb: f1, type: soft_finger, frame: world, normal: [-0.832143, -0.549236, -0.076671]}
  - {name: c2, limb: f2, type: soft_finger, frame: world, normal: [0.891723, -0.446039, -0.076671]}
  - {name: c3, limb: f3, type: soft_finger, frame: world, normal: [-0.059581, 0.995275, -0.076671]}
weights:
  Wu: [1, 1, 1, 0.0016, 0.0016, 0.0016]
  Ww: [1, 1, 1, 625, 625, 625]
