# The Panda's parallel gripper holding a box: two fingers read from a URDF file, one a mimic joint.
#
# The hand of panda_arm.urdf, fixed in the world (its frame is the world's), gives two
# limbs: panda_hand -> panda_leftfinger (panda_finger_joint1, prismatic along +y, actuated) and
# panda_hand -> panda_rightfinger (panda_finger_joint2, along -y), which the URDF makes follow the
# first (`<mimic joint="panda_finger_joint1">`): one actuator closes both fingers. Each finger,
# opened 0.02 m, touches the 0.04 m wide box at its pad, 0.045 m along the finger, with a
# frictional point contact (`hard_finger`) whose normal points into the box; p is the box's centre.
#
# What the numbers mean (q_a = 1, q_p = 0, t = 6, d = 6), each by hand in the comment of
# tests/test_urdf_robots.py:
# - dof 1 = indeterminacy 1: the box can spin about the line through the two contacts with the
#   finger locked (two point contacts do not stop it); the finger cannot move the box
#   (coordinated 0): closing both fingers only squeezes.
# - internal_forces 1: the squeeze, which loads the actuator (hyperstatic 0); structural 5: the
#   other contact forces are resisted by the hand's structure without loading the actuator.
name: panda-gripper
object:
  position: [0, 0, 0.1034]
limbs:
  - name: left
    urdf: {file: panda_arm.urdf, base_link: panda_hand, tip_link: panda_leftfinger}
    q: {panda_finger_joint1: 0.02}
  - name: right
    urdf: {file: panda_arm.urdf, base_link: panda_hand, tip_link: panda_rightfinger}
contacts:
  - {name: left_pad, limb: left, link: panda_leftfinger, type: hard_finger, position: [0, 0, 0.045], normal: [0, -1, 0]}
  - {name: right_pad, limb: right, link: panda_rightfinger, type: hard_finger, position: [0, 0, 0.045], normal: [0, 1, 0]}
