# A planar 3-RPR parallel manipulator (the planar Stewart platform): limbs with a prismatic joint,
# and planar revolute joint-contacts.
#
# Base pivots on a circle of radius 1 m at 90, 210, 330 deg; platform pins on a circle of radius
# 0.3 m about p = (0.1, 0.05) at 150, 270, 30 deg (metres, degrees). Each leg: a passive revolute
# joint at its base pivot, an actuated prismatic joint along the leg, and a pin (planar `revolute`
# joint-contact) with the platform, the object.
# A prismatic joint of a planar file must slide in the plane: standard DH slides it along z of the
# frame before it, so the base revolute row has alpha 90 (its z is then the in-plane direction at
# theta - 90 deg: theta = leg direction + 90) and the prismatic row alpha -90 turns z back normal
# to the plane.
#
# What the numbers mean (q_a = 3, q_p = 3, t = 6, d = 3):
# - dof 3 = coordinated 3 (x22): every platform motion needs the legs to extend and to turn.
#   Unlike the spatial Stewart platform, a planar leg cannot spin about its own axis:
#   passive_free 0.
# - internal_forces 3 (6 - 3), none in equilibrium: a leg can only push along itself (its base
#   joint and its pin take no moment), and three leg forces map one to one to platform wrenches.
# Expected: kinematic = eig((J^T J)^-1) with J the legs' inverse Jacobian, rows [n_i^T,
# (a_i - p) x n_i] (the test): 3.988 (mostly rotation: 2 rad/s per m/s of leg speed), 0.7591,
# 0.5931; force indices the reciprocals 1.686, 1.317, 0.2508. Identity weights: u mixes m/s and
# rad/s.
name: planar-3rpr
planar: true
angle_unit: deg
object:
  position: [0.1, 0.05]
limbs:
  - name: leg1
    base: {position: [0, 1]}
    joints:
      - {name: r1, type: revolute, actuated: false, theta: -11.2967, alpha: 90}
      - {name: p1, type: prismatic, actuated: true, d: 0.815805, alpha: -90}
  - name: leg2
    base: {position: [-0.866025, -0.5]}
    joints:
      - {name: r2, type: revolute, actuated: false, theta: 104.5094, alpha: 90}
      - {name: p2, type: prismatic, actuated: true, d: 0.997850, alpha: -90}
  - name: leg3
    base: {position: [0.866025, -0.5]}
    joints:
      - {name: r3, type: revolute, actuated: false, theta: -144.1267, alpha: 90}
      - {name: p3, type: prismatic, actuated: true, d: 0.863861, alpha: -90}
contacts:
  - {name: pin1, limb: leg1, type: revolute}
  - {name: pin2, limb: leg2, type: revolute}
  - {name: pin3, limb: leg3, type: revolute}
