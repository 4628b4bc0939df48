# A spatial three-finger grasp with hard-finger contacts (sticking fingertips), made to be swept:
#
#   manip sweep specs/three_finger_hard.yaml --vary object.z=0.040:0.060:11
#
# lifts the ball from 4 to 6 cm with its position's x, y and its orientation held, the nine
# finger joints solved (the inverse kinematics of the closed chains); each fingertip stays at the
# same point of the ball (a hard finger passes the three force components: no rolling, no slip).
#
# Three fingers from a circle of radius 9 cm at 90, 210, 330 deg (metres, degrees), each an
# abduction joint about the vertical (alpha 90 makes the next axes horizontal) and MCP and PIP
# flexion joints (links 5 and 4 cm), all actuated, at 60 and -50 deg. Each finger's plane is
# turned 25 deg off the ball centre. The three fingertips lie in the plane z = 0.050247, at
# 0.041734 from the ball centre p (their centroid); the normals (world frame) point from each
# fingertip to p.
#
# What the numbers mean (q_a = 9, q_p = 0, t = 9, d = 6): dof 6 = coordinated 6: each finger's
# three joints are fixed by its three contact rows, and the hand moves the ball in all six
# directions; internal_forces 3 (the squeezes between the fingers).
name: three-finger-hard
angle_unit: deg
object:
  position: [0, 0, 0.050247]
limbs:
  - name: f1
    base: {position: [0, 0.09, 0]}
    joints:
      - {name: f1_abd, type: revolute, actuated: true, theta: -65, alpha: 90}
      - {name: f1_mcp, type: revolute, actuated: true, theta: 60, a: 0.05}
      - {name: f1_pip, type: revolute, actuated: true, theta: -50, a: 0.04}
  - name: f2
    base: {position: [-0.0779423, -0.045, 0]}
    joints:
      - {name: f2_abd, type: revolute, actuated: true, theta: 55, alpha: 90}
      - {name: f2_mcp, type: revolute, actuated: true, theta: 60, a: 0.05}
      - {name: f2_pip, type: revolute, actuated: true, theta: -50, a: 0.04}
  - name: f3
    base: {position: [0.0779423, -0.045, 0]}
    joints:
      - {name: f3_abd, type: revolute, actuated: true, theta: 175, alpha: 90}
      - {name: f3_mcp, type: revolute, actuated: true, theta: 60, a: 0.05}
      - {name: f3_pip, type: revolute, actuated: true, theta: -50, a: 0.04}
contacts:
  - {name: c1, limb: f1, type: hard_finger, frame: world, normal: [-0.652071, -0.758158, 0]}
  - {name: c2, limb: f2, type: hard_finger, frame: world, normal: [0.982619, -0.185631, 0]}
  - {name: c3, limb: f3, type: hard_finger, frame: world, normal: [-0.330548, 0.943789, 0]}
