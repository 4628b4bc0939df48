# PUMA 560 holding a tool, written in modified (Craig) DH with angles in degrees.
#
# A PUMA 560 (the standard DH table of Corke's Robotics Toolbox: a2 = 0.4318, d3 = 0.15005,
# a3 = 0.0203, d4 = 0.4318 m, a spherical wrist) at q = (20, -40, 30, 15, 50, -25) deg holds a
# tool, the object, welded to its flange 0.1 m along the wrist axis (a 3D `complete` contact on
# link 6); p is the tool's tip, 0.2 m along the wrist axis from the wrist centre (metres).
# The same arm is written three ways, with identical results (tests/test_examples.py):
# puma560_standard_deg.yaml, puma560_standard_rad.yaml (the same table in radians, to 16 digits),
# and puma560_modified_deg.yaml (modified, Craig, DH): modified row i takes alpha and a of standard
# row i - 1 (0 and 0 for the first), theta_i and d_i unchanged. The last standard row has
# a = alpha = 0, so link frame 6, and with it the flange contact, is the same in both conventions.
# (Craig's own PUMA table differs by the signs of some alphas: his frames are chosen differently.)
#
# What the numbers mean (q_a = 6, q_p = 0, t = 6, d = 6):
# - dof 6 = coordinated 6 (x23): a regular six-axis arm moves its tool in every direction; no
#   redundancy, no indeterminacy, no internal or structural forces (one rigid contact).
# Expected: kinematic = eig(J J^T), J the 6x6 Jacobian of the tool twist at p (the test): 3.347,
# 2.633, 0.4369, 0.1243, 0.09424, 0.06487 (identity weights: m/s and rad/s per rad/s); force
# indices the reciprocals 15.42, 10.61, 8.044, 2.289, 0.3797, 0.2988.
name: puma560-modified-deg
angle_unit: deg
object:
  position: [0.348984, -0.074858, 0.296462]
limbs:
  - name: puma
    base: {position: [0, 0, 0]}
    convention: modified
    joints:
      - {name: q1, type: revolute, actuated: true, alpha: 0, a: 0, theta: 20, d: 0}
      - {name: q2, type: revolute, actuated: true, alpha: 90, a: 0, theta: -40, d: 0}
      - {name: q3, type: revolute, actuated: true, alpha: 0, a: 0.4318, theta: 30, d: 0.15005}
      - {name: q4, type: revolute, actuated: true, alpha: -90, a: 0.0203, theta: 15, d: 0.4318}
      - {name: q5, type: revolute, actuated: true, alpha: 90, a: 0, theta: 50, d: 0}
      - {name: q6, type: revolute, actuated: true, alpha: -90, a: 0, theta: -25, d: 0}
contacts:
  - {name: flange, limb: puma, link: 6, type: complete, position: [0, 0, 0.1]}
