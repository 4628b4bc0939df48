# A disc cam with a flat-faced follower: the frictionless line contact, a 3D prismatic
# joint-contact, and a hyperstatic system reported as such.
#
# An eccentric disc cam (radius 0.04 m, eccentricity 0.015 m; metres, degrees) on a shaft along
# world x (the base is pitched 90 deg so the joint axis z points along x) lifts a flat-faced
# follower, the object, which slides vertically in a guide: a `prismatic` joint-contact with the
# ground (link 0 of the cam's limb), axis z. At the instant modelled the disc centre is at
# (0, 0.01, 0.0112), so the disc touches the follower's face along the line y = 0.01, z = 0.0512
# across the cam's width: a frictionless `line` contact, normal z, tangent x (it passes the normal
# force and the moment about y = z x x). The contact data are in the world frame, on the cam
# (link 1), whose angle enters only through them (theta 0). p is on the follower's face.
#
# What the numbers mean (q_a = 1, q_p = 0, t = 7, d = 6):
# - dof 1 = coordinated 1 (x23): the follower lifts at z_dot = 0.01 w (the contact's offset y
#   from the shaft).
# - hyperstatic 1: the line contact and the guide both resist tilting the follower about y. Their
#   two moments can cancel each other with no wrench on the follower and no torque on the shaft
#   (which turns about x): how the line's pressure is distributed along the cam's width is
#   statically indeterminate. The tool warns and leaves it out of the force indices; it is also
#   the one internal force and one of the 6 structural ones.
# - structural 6 - hyperstatic 1 = 5 infinite passive force eigenvalues: the guide takes every load
#   except the lift.
# Expected: kinematic 1e-4 ((m/s)^2 per (rad/s)^2); force 1e4 (100 N of lift per N m on the
# shaft). A crowned follower (cam_crowned_follower.yaml, a point contact) moves and loads alike and
# is not hyperstatic: the reason cam followers are crowned.
name: cam-flat-follower
angle_unit: deg
object:
  position: [0, 0, 0.0512]
limbs:
  - name: cam
    base: {position: [0, 0, 0], rpy: [0, 90, 0]}
    joints:
      - {name: shaft, type: revolute, actuated: true, theta: 0}
contacts:
  - {name: face, limb: cam, type: line, frame: world, position: [0, 0.01, 0.0512], normal: [0, 0, 1], tangent: [1, 0, 0]}
  - {name: guide, limb: cam, link: 0, type: prismatic, frame: world, position: [0, 0, 0.0512], axis: [0, 0, 1]}
