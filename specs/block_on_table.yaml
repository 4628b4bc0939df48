# A block on a frictionless table, pushed by a fingertip: the frictionless planar contact (3D) and
# the hard finger.
#
# A 0.12 m cube rests on a frictionless table: a `planar` contact (normal force and the two tilting
# moments) between the block's bottom face and the floor, which is link 0 of the arm standing on
# it. A 3R elbow arm (waist about the vertical, shoulder 0.4 m above the table, upper arm 0.4,
# forearm 0.35 m) at 20, 0, -75 deg touches the block's side face with its fingertip at
# (0.461, 0.168, 0.062): a `hard_finger` (a point contact with friction: three force components).
# p is the block's centre (metres, degrees).
#
# What the numbers mean (q_a = 3, q_p = 0, t = 6, d = 6):
# - object_free 1 = indeterminacy 1: with the arm locked, the block can still spin about the
#   vertical through the fingertip (a point contact passes no moment): the infinite eigenvalue of
#   kinematic_passive (R_pk).
# - coordinated 2 (x23): the fingertip drags the block across the table; dof 3 = 2 + the spin.
# - internal_forces 1 = equilibrium_internal: the finger pressing the block onto the table; the arm
#   feels it, so one torque combination only presses: the zero active force eigenvalue.
# - structural 3: the table's normal force and tilting moments load no joint; the table alone
#   carries the block's weight and resists tipping: 3 infinite passive force eigenvalues.
# Expected: kinematic 0.2397 and 0.07348, the worst case over the free spin: pencil of
# |v|^2 - (v . r)^2 / (1 + |r|^2), r = z x (p - c), against |J_v^-1 v|^2 (the test); force indices
# the reciprocals 13.61 and 4.172 (with a zero for the active one).
name: block-on-table
angle_unit: deg
object:
  position: [0.521001, 0.187791, 0.06]
limbs:
  - name: arm
    base: {position: [0, 0, 0]}
    joints:
      - {name: waist, type: revolute, actuated: true, theta: 20, d: 0.4, alpha: 90}
      - {name: shoulder, type: revolute, actuated: true, theta: 0, a: 0.4}
      - {name: elbow, type: revolute, actuated: true, theta: -75, a: 0.35}
contacts:
  - {name: fingertip, limb: arm, type: hard_finger}
  - {name: table, limb: arm, link: 0, type: planar, frame: world, position: [0.521001, 0.187791, 0], normal: [0, 0, 1]}
