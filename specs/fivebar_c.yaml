# Five-bar linkage of Bicchi & Prattichizzo (ICRA 1998), section 5, case c: all five joints actuated.
#
# Two limbs form a closed chain with the link j2-j3 as the reference member ("object"). Limb A is
# j1 and j2, limb B is j5, j4 and j3, every joint actuated. Each limb is welded to the object at
# its last frame's origin by a planar complete-constraint contact.
#
# Expected (paper): kinematic eigenvalues 0.63 and 0.17; no redundancy, no indeterminacy;
# 3 internal forces (dim ker G) and 1 structural wrench (dim ker J^T); the passive force
# ellipsoid has one infinite eigenvalue; the active force ellipsoid has 5 eigenvalues, 3 of them
# zero (the internal forces that the five actuators can load without any wrench on the object).
# Geometry from math.md (the paper gives none).
name: fivebar-c
planar: true
angle_unit: rad
object:
  position: [1.556485, 0.697793, 0]
limbs:
  - name: A
    base: {position: [0, 0, 0]}
    convention: standard
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.587204, a: 1.092033}
      - {name: j2, type: revolute, actuated: true, theta: -0.444875, a: 0}
  - name: B
    base: {position: [2, 0, 0]}
    joints:
      - {name: j5, type: revolute, actuated: true, theta: 2.399493, a: 1.362410}
      - {name: j4, type: revolute, actuated: true, theta: -2.506863, a: 1.215022}
      - {name: j3, type: revolute, actuated: true, theta: 3.391292, a: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, link: 3, type: complete}
