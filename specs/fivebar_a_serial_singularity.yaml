# Five-bar of section 5, case a (j1 and j5 actuated), at a singularity of limb B: link j4-j3 folded
# back over link j5-j4 (theta4 = pi), a "serial" or type-I singularity.
#
# Same links as fivebar_a.yaml (radians, lengths 1.092033, 1.307975 (the object), 1.215022,
# 1.362410, ground 2). theta1 is unchanged (0.587204); limb B folds (theta4 = pi exactly, so j3
# lies on the line j5-j4, 0.147388 from j5) and theta5 = 0.694395 keeps the object's length.
#
# What changes from fivebar_a (dof 2, coordinated 2, two kinematic eigenvalues):
# - actuated_passive_coordinated (x21) 0 -> 1: the folded limb moves j3 only across its own line,
#   so with the object locked j5 can still turn (j4 and j3 following): an actuator motion that does
#   nothing. dof and coordinated stay 2, all_coordinated 2 -> 1.
# - one kinematic eigenvalue instead of two: the index optimises that useless motion away, and the
#   object's motion follows from j1 alone. kinematic_active (R_ak), which does not optimise,
#   shows it as a zero eigenvalue (principal joint direction: j5 alone).
# - structural 1 -> 2: a force on the object along the folded limb runs through j3, j4 and j5 and
#   loads no joint: the passive force index gains an infinite eigenvalue (two in all).
# Expected: kinematic 1.128 (the closed form in the test); kinematic_active 1.128 and 0; active
# force 0.8865 = 1 / 1.128; passive force 0.8865 and two infinite.
name: fivebar-a-serial-singularity
planar: true
angle_unit: rad
object:
  position: [1.511184, 0.349671]
limbs:
  - name: A
    base: {position: [0, 0]}
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.587204, a: 1.092033}
      - {name: j2, type: revolute, actuated: false, theta: -0.988332, a: 0}
  - name: B
    base: {position: [2, 0]}
    joints:
      - {name: j5, type: revolute, actuated: true, theta: 0.694395, a: 1.362410}
      - {name: j4, type: revolute, actuated: false, theta: 3.141592653589793, a: 1.215022}
      - {name: j3, type: revolute, actuated: false, theta: 2.046069, a: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, type: complete}
