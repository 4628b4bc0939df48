# The five-bar with every length times 1e+09 and identity weights (units mixed in one norm):
# active force [4.87e-18, 3.48e-19] but passive force [5.17e-16, 1.45e-16] (they must coincide); no warning.
name: fivebar-a
planar: true
angle_unit: rad
object:
  position: [1556485000.0, 697793000.0, 0.0]
limbs:
- name: A
  base:
    position: [0.0, 0.0, 0.0]
  convention: standard
  joints:
  - {name: j1, type: revolute, actuated: true, theta: 0.587204, a: 1092033000.0}
  - {name: j2, type: revolute, actuated: false, theta: -0.444875, a: 0.0}
- name: B
  base:
    position: [2000000000.0, 0.0, 0.0]
  joints:
  - {name: j5, type: revolute, actuated: true, theta: 2.399493, a: 1362410000.0}
  - {name: j4, type: revolute, actuated: false, theta: -2.506863, a: 1215022000.0}
  - {name: j3, type: revolute, actuated: false, theta: 3.391292, a: 0.0}
contacts:
- {name: cA, limb: A, type: complete}
- {name: cB, limb: B, link: 3, type: complete}
