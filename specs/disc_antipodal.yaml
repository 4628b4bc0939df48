# A planar antipodal two-finger grasp of a disc with friction (docs/closure.md).
#
# Two 2R fingers (links 0.25 and 0.20 m, all joints actuated), mirror images, from (-0.3, 0) at
# 75, -45 deg and from (0.3, 0) at 105, 45 deg, touch a disc of radius 0.062 m centred at
# (0, 0.341481) at its leftmost and rightmost points, normals into the disc (world frame), with
# friction mu = 1 (hard fingers: two force rows each, two exact cone edges n +- mu e).
#
# What the closure numbers mean:
# - force_closure: the line through the contacts is the normals' line, inside both cones
#   (Nguyen 1988); margin 1: the squeeze loads the four edges evenly.
# - epsilon = mu / sqrt(2 + mu^2) = 0.577350 with the moments about the centre divided by the
#   radius (torque_scale, the largest distance from p to a contact): the edge wrenches
#   (+-1, +-1, +-1) with two signs tied are a regular tetrahedron, whose facets are 1/sqrt(3) from
#   the origin; gws_volume 8/3 (the tetrahedron of edge 2 sqrt(2)).
# - load: the disc's weight of 1 N ([0, -1, 0] at p) is borne, each finger pressing at least
#   0.5 N to hold 0.5 N by friction; the least squeeze is on the cones' edges, and twice it leaves
#   each finger half its friction unused (friction margin 0.5).
name: disc-antipodal
planar: true
angle_unit: deg
object:
  position: [0, 0.341481]
  load: [0, -1, 0]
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
  - {name: cL, limb: left, type: hard_finger, position: [-0.062, 0.341481], normal: [1, 0], frame: world, friction: 1}
  - {name: cR, limb: right, type: hard_finger, position: [0.062, 0.341481], normal: [-1, 0], frame: world, friction: 1}
