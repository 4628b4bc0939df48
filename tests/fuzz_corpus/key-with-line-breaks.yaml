# A quoted key holding NEL, LINE SEPARATOR and LF: the message printed them raw and broke its line.
name: fivebar-a
planar: true
angle_unit: rad
object:
  position: [1.556485, 0.697793, 0]
limbs:
  - name: A
    base: {position: [0, 0, 0]}
    convention: standard
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.587204, "th\x85e\u2028ta\nx": 1, a: 1.092033}
      - {name: j2, type: revolute, actuated: false, theta: -0.444875, a: 0}
  - name: B
    base: {position: [2, 0, 0]}
    joints:
      - {name: j5, type: revolute, actuated: true, theta: 2.399493, a: 1.362410}
      - {name: j4, type: revolute, actuated: false, theta: -2.506863, a: 1.215022}
      - {name: j3, type: revolute, actuated: false, theta: 3.391292, a: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, link: 3, type: complete}
