# The Stewart platform (stewart.yaml) with leg limits: velocity and force polytopes in 6 dimensions.
#
# Each prismatic leg moves at most 0.1 m/s either way and exerts between -500 N and 1000 N along
# its axis (`torque_limit: [-500, 1000]`: a force for a prismatic joint, min < max).
# What the numbers mean (q_a = 6, q_p = 18, d = 6):
# - velocity polytope: 64 vertices (the image of the 6-dimensional box of leg rates by the
#   inverse of the legs' Jacobian), full-dimensional; every translation up to 0.1 m/s and every
#   rotation up to 0.1713 rad/s of the platform is reachable. The legs' free spins are passive
#   motions that move nothing: no unbounded direction.
# - force polytope: 64 vertices, full-dimensional; any force up to 633 N or moment up to 518 N*m.
name: stewart-limits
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
      - {name: l1, type: prismatic, actuated: true, d: 1.149247, velocity_limit: 0.1, torque_limit: [-500, 1000]}
  - name: leg2
    base: {position: [0.965926, 0.258819, 0]}
    joints:
      - {name: s2a, type: revolute, actuated: false, theta: 163.0152, alpha: -90}
      - {name: s2b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s2c, type: revolute, actuated: false, theta: 0}
      - {name: l2, type: prismatic, actuated: true, d: 1.149247, velocity_limit: 0.1, torque_limit: [-500, 1000]}
  - name: leg3
    base: {position: [-0.258819, 0.965926, 0]}
    joints:
      - {name: s3a, type: revolute, actuated: false, theta: -43.0152, alpha: -90}
      - {name: s3b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s3c, type: revolute, actuated: false, theta: 0}
      - {name: l3, type: prismatic, actuated: true, d: 1.149247, velocity_limit: 0.1, torque_limit: [-500, 1000]}
  - name: leg4
    base: {position: [-0.707107, 0.707107, 0]}
    joints:
      - {name: s4a, type: revolute, actuated: false, theta: -76.9848, alpha: -90}
      - {name: s4b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s4c, type: revolute, actuated: false, theta: 0}
      - {name: l4, type: prismatic, actuated: true, d: 1.149247, velocity_limit: 0.1, torque_limit: [-500, 1000]}
  - name: leg5
    base: {position: [-0.707107, -0.707107, 0]}
    joints:
      - {name: s5a, type: revolute, actuated: false, theta: 76.9848, alpha: -90}
      - {name: s5b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s5c, type: revolute, actuated: false, theta: 0}
      - {name: l5, type: prismatic, actuated: true, d: 1.149247, velocity_limit: 0.1, torque_limit: [-500, 1000]}
  - name: leg6
    base: {position: [-0.258819, -0.965926, 0]}
    joints:
      - {name: s6a, type: revolute, actuated: false, theta: 43.0152, alpha: -90}
      - {name: s6b, type: revolute, actuated: false, theta: 29.5257, alpha: 90}
      - {name: s6c, type: revolute, actuated: false, theta: 0}
      - {name: l6, type: prismatic, actuated: true, d: 1.149247, velocity_limit: 0.1, torque_limit: [-500, 1000]}
contacts:
  - {name: c1, limb: leg1, type: spherical}
  - {name: c2, limb: leg2, type: spherical}
  - {name: c3, limb: leg3, type: spherical}
  - {name: c4, limb: leg4, type: spherical}
  - {name: c5, limb: leg5, type: spherical}
  - {name: c6, limb: leg6, type: spherical}
