# The five-bar with every length times 1e-09 and identity weights (units mixed in one norm):
# kinematic [10.92, 8.7e-18] (the second is 6.8e-19: about 13 times too large), active force [1.47e18, 0.0] with "zero: 0", passive force [1.47e18, 778] where it must equal the active one; no warning.
name: fivebar-a
planar: true
angle_unit: rad
object:
  position: [1.556485e-09, 6.977930000000001e-10, 0.0]
limbs:
- name: A
  base:
    position: [0.0, 0.0, 0.0]
  convention: standard
  joints:
  - {name: j1, type: revolute, actuated: true, theta: 0.587204, a: 1.0920330000000001e-09}
  - {name: j2, type: revolute, actuated: false, theta: -0.444875, a: 0.0}
- name: B
  base:
    position: [2.0e-09, 0.0, 0.0]
  joints:
  - {name: j5, type: revolute, actuated: true, theta: 2.399493, a: 1.36241e-09}
  - {name: j4, type: revolute, actuated: false, theta: -2.506863, a: 1.215022e-09}
  - {name: j3, type: revolute, actuated: false, theta: 3.391292, a: 0.0}
contacts:
- {name: cA, limb: A, type: complete}
- {name: cB, limb: B, link: 3, type: complete}
