# A rolling pin on a table, pushed by a linear actuator: the line contact with friction, a point
# contact in 3D, and a spatial limb with a prismatic joint.
#
# A cylinder of radius 0.03 m lies along y on a table with friction (metres, degrees), p on its
# axis at (0.5, 0.2, 0.03). The table touches it along the bottom generatrix: a `line_friction`
# contact (three force components and the moments about the two axes normal to the line), on
# link 0 of the pusher's limb (the ground), tangent = the line (y), normal z. A ram, a prismatic
# joint whose base is pitched 90 deg so that it slides along world x, pushes the cylinder at the
# height of its axis through a frictionless `point` contact (normal x).
#
# The only motion the table allows is rolling about the contact line: at rate w the axis moves
# at r w along x, and the ram must move with it.
# What the numbers mean (q_a = 1, q_p = 0, t = 6, d = 6):
# - dof 1 = coordinated 1 (x23); no internal force (G is 6x6 regular).
# - structural 5: everything but the push along x is taken by the table: 5 infinite passive force
#   eigenvalues.
# Expected: kinematic (r^2 + 1) / r^2 = 1112 (the test): identity weights add 1 (m/s)^2 of
# translation to (33.3 rad/s)^2 of rolling per m/s of the ram, so the index speaks of spin;
# Wu = diag(1, 1, 1, r^2, r^2, r^2) would make it 2 (surface speeds only). Force 8.992e-04.
name: rolling-pin
angle_unit: deg
object:
  position: [0.5, 0.2, 0.03]
limbs:
  - name: pusher
    base: {position: [0.3, 0.2, 0.03], rpy: [0, 90, 0]}
    joints:
      - {name: ram, type: prismatic, actuated: true, d: 0.17}
contacts:
  - {name: push, limb: pusher, type: point, frame: world, normal: [1, 0, 0]}
  - {name: table, limb: pusher, link: 0, type: line_friction, frame: world, position: [0.5, 0.2, 0], normal: [0, 0, 1], tangent: [0, 1, 0]}
