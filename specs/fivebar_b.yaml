# Five-bar linkage of Bicchi & Prattichizzo (ICRA 1998), section 5, case b: joints 2 and 4 actuated.
#
# Two limbs form a closed chain with the link j2-j3 as the reference member ("object"). Limb A is
# j1 (passive) and j2 (actuated); limb B is j5 (passive), j4 (actuated) and j3 (passive). Each
# limb is welded to the object at its last frame's origin by a planar complete-constraint
# contact, so j2 and j3 are the pins between the limbs and the object.
#
# Expected (paper): kinematic eigenvalues 1.55 and 0.32; no redundancy, no indeterminacy;
# 3 internal forces (dim ker G) and 1 structural wrench (dim ker J^T); the passive force
# ellipsoid has one infinite eigenvalue. Actuating the inner joints makes the ellipses rounder
# than in case a (kinematic ratio 4.8 against 22). Geometry from math.md (the paper gives none).
name: fivebar-b
planar: true
angle_unit: rad
object:
  position: [1.556485, 0.697793, 0]
limbs:
  - name: A
    base: {position: [0, 0, 0]}
    convention: standard
    joints:
      - {name: j1, type: revolute, actuated: false, theta: 0.587204, a: 1.092033}
      - {name: j2, type: revolute, actuated: true, theta: -0.444875, a: 0}
  - name: B
    base: {position: [2, 0, 0]}
    joints:
      - {name: j5, type: revolute, actuated: false, theta: 2.399493, a: 1.362410}
      - {name: j4, type: revolute, actuated: true, theta: -2.506863, a: 1.215022}
      - {name: j3, type: revolute, actuated: false, theta: 3.391292, a: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, link: 3, type: complete}
