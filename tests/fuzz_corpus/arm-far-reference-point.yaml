# A planar 4R arm of about 3 units, hard finger at the tip, with the reference point 2292 away:
# kinematic [4.6287, 5.5789e-08] but kinematic_passive [4.6287, 5.5487e-08] (they must coincide; brute force: 5.5789e-08).
name: planar-4r
planar: true
object:
  position: [2292.136513717858, 1.5486597647968658]
limbs:
- name: arm
  base:
    position: [0.0, 0.0]
  joints:
  - {name: q1, type: revolute, actuated: true, theta: 0.3, a: 1.0}
  - {name: q2, type: revolute, actuated: true, theta: 0.5, a: 0.8}
  - {name: q3, type: revolute, actuated: true, theta: -0.4, a: 0.6}
  - {name: q4, type: revolute, actuated: true, theta: 0.7, a: 0.5}
contacts:
- {name: weld, limb: arm, type: hard_finger}
