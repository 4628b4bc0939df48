# A door pushed open by an arm: the revolute joint-contact in 3D, and a hard finger.
#
# The door, the object, hangs on a vertical hinge through the origin: a `revolute` joint-contact
# (three force components and the moments about the two axes normal to the hinge) between the door
# and the floor, which is link 0 of the arm standing on it. A 3R elbow arm based at (0.9, -0.5, 0)
# (waist about the vertical, shoulder 0.8 m above the floor, upper arm 0.5, forearm 0.45 m) at
# 105, -10, 45 deg holds the door at its handle, (0.677, 0.332, 0.971), with a `hard_finger`
# (three force components): the handle is 0.754 m from the hinge, the door open 26.1 deg. p is on
# the hinge axis, so the door's twist there is a pure rotation about z (metres, degrees).
#
# What the numbers mean (q_a = 3, q_p = 0, t = 8, d = 6):
# - dof 1 = coordinated 1 (x23): the arm swings the door. The fingertip is held on the handle's
#   circle, so two of the arm's three motions are blocked: no redundancy.
# - internal_forces 2 = equilibrium_internal: the fingertip pushing along the door towards the
#   hinge, or vertically, is taken by the hinge: 2 zero active force eigenvalues.
# - structural 5: the hinge takes every load except a moment about its axis: 5 infinite passive
#   force eigenvalues.
# Expected: kinematic 0.05263 = 1 / |J_v^-1 (z x (c - h))|^2, (rad/s)^2 of the door per (rad/s)^2
# of the minimum joint speed (J_v the arm's fingertip Jacobian; the test); force 19.00 =
# 1 / 0.05263 (4.36 N m about the hinge per N m at the joints), with 2 zeros (active force) or
# 5 infinite (passive force).
name: door
angle_unit: deg
object:
  position: [0, 0, 1.0]
limbs:
  - name: arm
    base: {position: [0.9, -0.5, 0]}
    joints:
      - {name: waist, type: revolute, actuated: true, theta: 105, d: 0.8, alpha: 90}
      - {name: shoulder, type: revolute, actuated: true, theta: -10, a: 0.5}
      - {name: elbow, type: revolute, actuated: true, theta: 45, a: 0.45}
contacts:
  - {name: handle, limb: arm, type: hard_finger}
  - {name: hinge, limb: arm, link: 0, type: revolute, frame: world, position: [0, 0, 1.0], axis: [0, 0, 1]}
