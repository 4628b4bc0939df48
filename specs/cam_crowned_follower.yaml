# The disc cam of cam_flat_follower.yaml with a crowned follower: a frictionless point contact in
# 3D, and a 3D prismatic joint-contact; the same mechanism made isostatic.
#
# Same cam (radius 0.04 m, eccentricity 0.015 m, shaft along world x; metres, degrees) and guide
# (a `prismatic` joint-contact with the ground, axis z). The follower's face is crowned (slightly
# convex across the cam's width), so it touches the disc at one point, (0, 0.01, 0.0512), instead
# of along a line: a frictionless `point` contact with normal z.
#
# What the numbers mean (q_a = 1, q_p = 0, t = 6, d = 6):
# - dof 1 = coordinated 1 (x23): the follower lifts at 0.01 m/s per rad/s, as with the flat face.
# - hyperstatic 0 and internal_forces 0: the point contact passes no tilting moment, so the guide
#   alone takes it; every contact force now follows from statics.
# - structural 5: the guide takes every load except the lift: 5 infinite passive force eigenvalues.
# Expected: kinematic 1e-4 and force 1e4, exactly those of the flat follower (the test).
name: cam-crowned-follower
angle_unit: deg
object:
  position: [0, 0, 0.0512]
limbs:
  - name: cam
    base: {position: [0, 0, 0], rpy: [0, 90, 0]}
    joints:
      - {name: shaft, type: revolute, actuated: true, theta: 0}
contacts:
  - {name: face, limb: cam, type: point, frame: world, position: [0, 0.01, 0.0512], normal: [0, 0, 1]}
  - {name: guide, limb: cam, link: 0, type: prismatic, frame: world, position: [0, 0, 0.0512], axis: [0, 0, 1]}
