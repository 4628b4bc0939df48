# The two fingers of two_finger_frictionless.yaml with friction (hard-finger contacts), springs
# and a preload: a compliant grasp (docs/compliance.md).
#
# - Contacts: stiffness 1000 N/m across the faces (x), 500 N/m along them (y), in the order of
#   their rows (fx, fy, world frame). Joints: servo stiffness 30 and 20 N m/rad, written per degree
#   (the file is in degrees): 0.5236 and 0.3491 N m/deg.
# - Preload: each finger squeezes with 5 N and carries 1 N of the box's weight (2 N down, held):
#   G t0 = (0, 2, 0), the load it holds. The preload adds the geometric stiffness of the forces
#   turning with the fingertips and acting at the box's points, which move with the box.
# - The squeeze lowers the stiffness of the spin: forces of fixed direction on points that turn
#   with the box make a moment that turns it further (-0.62 N m/rad here); the fingers' springs
#   hold it. With joints ten times softer the spin's stiffness is negative: a warning.
# - Expected: no free and no rigid direction; 1 controllable internal force (the squeeze; the
#   rigid analysis: equilibrium_internal 1, hyperstatic 0); the internal_force index has one
#   eigenvalue. tests/test_compliance.py checks the compliance of this grasp against the
#   equilibrium of the nonlinear mechanism solved by scipy, and SynGrasp's formula without preload.
name: two-finger-compliant-preload
planar: true
angle_unit: deg
object:
  position: [0, 0.341481]
limbs:
  - name: left
    base: {position: [-0.3, 0]}
    joints:
      - {name: l1, type: revolute, actuated: true, theta: 75, a: 0.25, stiffness: 0.5236}
      - {name: l2, type: revolute, actuated: true, theta: -45, a: 0.2, stiffness: 0.3491}
  - name: right
    base: {position: [0.3, 0]}
    joints:
      - {name: r1, type: revolute, actuated: true, theta: 105, a: 0.25, stiffness: 0.5236}
      - {name: r2, type: revolute, actuated: true, theta: 45, a: 0.2, stiffness: 0.3491}
contacts:
  - {name: cL, limb: left, type: hard_finger, frame: world, stiffness: [1000, 500], preload: [5, 1]}
  - {name: cR, limb: right, type: hard_finger, frame: world, stiffness: [1000, 500], preload: [-5, 1]}
