# Two Panda arms holding a box, their limbs read from a URDF file.
#
# Each arm is the chain panda_link0 -> panda_hand of panda_arm.urdf (seven revolute joints,
# then the fixed flange and hand joints), placed by `base` facing the other across the y axis,
# both at q = (0, -0.3, 0, -2.2, 0, 1.9, 0.785) rad: the hands point down, 0.273 m apart. Each hand
# holds the box rigidly (a 3D `complete` contact) between its fingertips, 0.1034 m along the hand's
# z axis, which is where the box's centre p lies. The URDF's joint names get a prefix per arm,
# and the contacts name the link they touch (`panda_hand`) instead of counting links.
#
# What the numbers mean (q_a = 14, q_p = 0, t = 12, d = 6):
# - dof 8 = redundancy 2 + coordinated 6: each seven-joint arm has one self-motion that moves
#   neither hand (redundancy), and the pair moves the box in every direction (coordinated 6).
# - internal_forces 6: the arms can squeeze, stretch and twist the box (a wrench at each hand,
#   equal and opposite), all balanced by the actuators (equilibrium_internal 6, no passive joint).
# The Jacobians of the chain equal Pinocchio's for this URDF (tests/test_urdf_robots.py), and the
# analysis is invariant under a rigid motion of the whole scene (same test file).
name: dual-panda-box
object:
  position: [0, 0, 0.40279]
limbs:
  - name: left
    base: {position: [0, 0.6, 0], rpy: [0, 0, -1.5707963267948966]}
    urdf: {file: panda_arm.urdf, base_link: panda_link0, tip_link: panda_hand, prefix: l_}
    q: {panda_joint2: -0.3, panda_joint4: -2.2, panda_joint6: 1.9, panda_joint7: 0.785}
  - name: right
    base: {position: [0, -0.6, 0], rpy: [0, 0, 1.5707963267948966]}
    urdf: {file: panda_arm.urdf, base_link: panda_link0, tip_link: panda_hand, prefix: r_}
    q: {panda_joint2: -0.3, panda_joint4: -2.2, panda_joint6: 1.9, panda_joint7: 0.785}
contacts:
  - {name: left_grip, limb: left, link: panda_hand, type: complete, position: [0, 0, 0.1034]}
  - {name: right_grip, limb: right, link: panda_hand, type: complete, position: [0, 0, 0.1034]}
