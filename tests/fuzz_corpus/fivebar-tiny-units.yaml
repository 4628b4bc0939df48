# The five-bar with every length times 1e-117 and identity weights: kinematic eigenvalues [10.92, 0.0],
# with "zero: 0" and no warning (the second one, about 1e-234 times the first, is lost to round-off).
name: fivebar-a
planar: true
angle_unit: rad
object:
  position: [1.5564849999999999e-117, 6.97793e-118, 0.0]
limbs:
- name: A
  base:
    position: [0.0, 0.0, 0.0]
  convention: standard
  joints:
  - {name: j1, type: revolute, actuated: true, theta: 0.587204, a: 1.092033e-117}
  - {name: j2, type: revolute, actuated: false, theta: -0.444875, a: 0.0}
- name: B
  base:
    position: [2.0e-117, 0.0, 0.0]
  joints:
  - {name: j5, type: revolute, actuated: true, theta: 2.399493, a: 1.36241e-117}
  - {name: j4, type: revolute, actuated: false, theta: -2.506863, a: 1.2150220000000001e-117}
  - {name: j3, type: revolute, actuated: false, theta: 3.391292, a: 0.0}
contacts:
- {name: cA, limb: A, type: complete}
- {name: cB, limb: B, link: 3, type: complete}
