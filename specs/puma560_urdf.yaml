# PUMA 560 holding a tool, written as a hand-made URDF-style limb (`convention: urdf`).
#
# The arm of puma560_standard_rad.yaml (the standard DH table of Corke's Robotics Toolbox) at the
# same q. Each joint's `origin` is the pose of its frame in the previous link's frame, and the joint
# turns about `axis` of that frame: a standard DH row i (Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i))
# turns first and then carries the fixed part Tz(d_i) Tx(a_i) Rx(alpha_i), which becomes the origin
# of joint i + 1: xyz = [a_i, 0, d_i], rpy = [alpha_i, 0, 0]. The tool is a fixed joint 0.1 m
# along the wrist axis; the contact names its link (`tool`) instead of counting links.
# The results equal those of the DH files to rounding (tests/test_examples.py).
name: puma560-urdf
angle_unit: rad
object:
  position: [0.348984, -0.074858, 0.296462]
limbs:
  - name: puma
    convention: urdf
    joints:
      - {name: q1, type: revolute, actuated: true, axis: [0, 0, 1], theta: 0.3490658503988659, child: link1}
      - {name: q2, type: revolute, actuated: true, axis: [0, 0, 1], theta: -0.6981317007977318, child: link2,
         origin: {xyz: [0, 0, 0], rpy: [1.5707963267948966, 0, 0]}}
      - {name: q3, type: revolute, actuated: true, axis: [0, 0, 1], theta: 0.5235987755982988, child: link3,
         origin: {xyz: [0.4318, 0, 0]}}
      - {name: q4, type: revolute, actuated: true, axis: [0, 0, 1], theta: 0.2617993877991494, child: link4,
         origin: {xyz: [0.0203, 0, 0.15005], rpy: [-1.5707963267948966, 0, 0]}}
      - {name: q5, type: revolute, actuated: true, axis: [0, 0, 1], theta: 0.8726646259971648, child: link5,
         origin: {xyz: [0, 0, 0.4318], rpy: [1.5707963267948966, 0, 0]}}
      - {name: q6, type: revolute, actuated: true, axis: [0, 0, 1], theta: -0.4363323129985824, child: link6,
         origin: {rpy: [-1.5707963267948966, 0, 0]}}
      - {name: tool_joint, type: fixed, origin: {xyz: [0, 0, 0.1]}, child: tool}
contacts:
  - {name: flange, limb: puma, link: tool, type: complete}
