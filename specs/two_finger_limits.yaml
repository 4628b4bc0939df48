# The frictionless two-finger grasp (two_finger_frictionless.yaml) with limits, in degrees.
#
# Every finger joint turns at most 90 deg/s (the file is in degrees: pi/2 rad/s) and exerts at
# most 0.5 N*m either way.
# What the numbers mean (q_a = 4, q_p = 0, d = 3):
# - velocity polytope: a segment (1-dimensional, length 1.387 m/s) along x, the only motion the
#   fingers give the box; it is unbounded along the 2 indeterminate twists (sliding along y and
#   spinning, which the frictionless points cannot stop), so the rotation radius is infinite
#   (null in the JSON) and the translation radius 0.6935 is that of the segment along x.
# - force polytope: a segment of length 5.857 N along fx; no moment and no y force can be
#   exerted at all, so both radii are 0.
name: two-finger-limits
planar: true
angle_unit: deg
object:
  position: [0, 0.341481]
limbs:
  - name: left
    base: {position: [-0.3, 0]}
    joints:
      - {name: l1, type: revolute, actuated: true, theta: 75, a: 0.25, velocity_limit: 90, torque_limit: 0.5}
      - {name: l2, type: revolute, actuated: true, theta: -45, a: 0.2, velocity_limit: 90, torque_limit: 0.5}
  - name: right
    base: {position: [0.3, 0]}
    joints:
      - {name: r1, type: revolute, actuated: true, theta: 105, a: 0.25, velocity_limit: 90, torque_limit: 0.5}
      - {name: r2, type: revolute, actuated: true, theta: 45, a: 0.2, velocity_limit: 90, torque_limit: 0.5}
contacts:
  - {name: cL, limb: left, type: point, normal: [1, 0], frame: world}
  - {name: cR, limb: right, type: point, normal: [-1, 0], frame: world}
