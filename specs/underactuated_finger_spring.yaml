# An underactuated finger: two links, the proximal joint servoed (5 N m/rad), the distal one
# passive with a return spring (0.5 N m/rad), touching a box with a compliant hard-finger contact
# (2000 N/m in x and y, world frame) at its tip (docs/compliance.md).
#
# Without the spring the passive joint is free and the finger cannot resist the box's motion
# across the distal link: SynGrasp's formula inverts the joint stiffness and has no answer for it.
# With the spring: the stiffness of the series chain contact + joints, K = G (Kc^-1 + J Kq^-1 J^T)^-1 G^T
# on the box's translations; the spin about the contact point is free (one contact point).
# Expected: 2 principal stiffnesses, 1 free direction (the spin about the tip), none rigid;
# no internal force (one contact).
name: underactuated-finger-spring
planar: true
object:
  position: [0.25, 0.15]
limbs:
  - name: finger
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.5, a: 0.2, stiffness: 5}
      - {name: j2, type: revolute, actuated: false, theta: -0.9, a: 0.12, stiffness: 0.5}
contacts:
  - {name: tip, limb: finger, type: hard_finger, frame: world, stiffness: 2000}
