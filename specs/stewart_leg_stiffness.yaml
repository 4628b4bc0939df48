# The Stewart platform of stewart.yaml with a leg stiffness of 20000 N/m (the servoed prismatic
# actuators) and rigid spherical joints (docs/compliance.md).
#
# Expected (Gosselin, IEEE TRA 6(3), 1990): K = k J^T J, the rows of J the legs' unit line
# (Pluecker) coordinates [n_i; (a_i - p) x n_i]; the object compliance is its inverse: six
# finite principal stiffnesses, none free, none rigid, no controllable internal force (the 12
# internal forces of the spherical joints all load passive joints: equilibrium_internal 0).
# tests/test_compliance.py computes K from the leg lines.
name: stewart-leg-stiffness
angle_unit: deg
object:
  position: [0, 0, 1.0]
limbs:
  - name: leg1
    base: {position: [0.965926, -0.258819, 0]}
    joints:
      - {name: s1a, type: revolute, actuated: false, theta: -163.0152, alpha: -90}
      - {name: s1b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s1c, type: revolute, actuated: false, theta: 0}
      - {name: l1, type: prismatic, actuated: true, d: 1.149247, stiffness: 20000}
  - name: leg2
    base: {position: [0.965926, 0.258819, 0]}
    joints:
      - {name: s2a, type: revolute, actuated: false, theta: 163.0152, alpha: -90}
      - {name: s2b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s2c, type: revolute, actuated: false, theta: 0}
      - {name: l2, type: prismatic, actuated: true, d: 1.149247, stiffness: 20000}
  - name: leg3
    base: {position: [-0.258819, 0.965926, 0]}
    joints:
      - {name: s3a, type: revolute, actuated: false, theta: -43.0152, alpha: -90}
      - {name: s3b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s3c, type: revolute, actuated: false, theta: 0}
      - {name: l3, type: prismatic, actuated: true, d: 1.149247, stiffness: 20000}
  - name: leg4
    base: {position: [-0.707107, 0.707107, 0]}
    joints:
      - {name: s4a, type: revolute, actuated: false, theta: -76.9848, alpha: -90}
      - {name: s4b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s4c, type: revolute, actuated: false, theta: 0}
      - {name: l4, type: prismatic, actuated: true, d: 1.149247, stiffness: 20000}
  - name: leg5
    base: {position: [-0.707107, -0.707107, 0]}
    joints:
      - {name: s5a, type: revolute, actuated: false, theta: 76.9848, alpha: -90}
      - {name: s5b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s5c, type: revolute, actuated: false, theta: 0}
      - {name: l5, type: prismatic, actuated: true, d: 1.149247, stiffness: 20000}
  - name: leg6
    base: {position: [-0.258819, -0.965926, 0]}
    joints:
      - {name: s6a, type: revolute, actuated: false, theta: 43.0152, alpha: -90}
      - {name: s6b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s6c, type: revolute, actuated: false, theta: 0}
      - {name: l6, type: prismatic, actuated: true, d: 1.149247, stiffness: 20000}
contacts:
  - {name: c1, limb: leg1, type: spherical}
  - {name: c2, limb: leg2, type: spherical}
  - {name: c3, limb: leg3, type: spherical}
  - {name: c4, limb: leg4, type: spherical}
  - {name: c5, limb: leg5, type: spherical}
  - {name: c6, limb: leg6, type: spherical}
