# A quadruped standing on four point feet with friction (docs/closure.md), the legs of a Solo12-like
# robot written in the file (convention urdf): hips at (+-0.19, +-0.10) of the trunk, a hip
# abduction joint about x, hip and knee flexion about y offset 0.06 m sideways, thigh and shank
# 0.16 m, the knees bent at 0.8 / -1.6 rad (the hind legs mirrored).
#
# The trunk is held (every leg's base at (0, 0, 0.25)) and the ground is the object: each foot
# presses it down (normal [0, 0, -1] into the ground, friction 0.6). The trunk's weight of 25 N
# (a 2.5 kg robot) is borne as its reaction on the ground, the load [0, 0, 25, 0, 0, 0] at p, the
# trunk's centre: G t = -load, so the feet press the ground with 25 N in all.
#
# What the closure numbers mean:
# - force_closure false: feet on the ground cannot pull it; the cones span every wrench (rank 6)
#   but no internal force is strictly inside all four (they would have to press the ground with
#   no net force). The margin and epsilon are 0: every edge wrench has the vertical force -1, so
#   their hull lies in one hyperplane, away from the origin.
# - load feasible: the feet bear 6.25 N each (the feet are symmetric about p), straight down
#   (friction margins 1; with vertical normals the total normal force is the weight, 25 N, and
#   the smallest edge coordinate is 25 / 32 = 0.78125 N); the joint torques that hold it, 0.375 N m
#   at the hips' abduction and 0.717 N m at the knees (give the joints a torque_limit and the load
#   must also be borne within it: tests/test_friction.py). A lateral
#   push beyond 0.6 x 25 = 15 N (manip analyze --load 16,0,25,0,0,0) is not borne: the cones fail.
name: quadruped-standing
object:
  position: [0, 0, 0.25]
  load: [0, 0, 25, 0, 0, 0]
limbs:
  - name: FL
    convention: urdf
    base: {position: [0, 0, 0.25]}
    joints:
      - {name: FL_HAA, type: revolute, actuated: true, origin: {xyz: [0.19, 0.1, 0]}, axis: [1, 0, 0], theta: 0}
      - {name: FL_HFE, type: revolute, actuated: true, origin: {xyz: [0, 0.06, 0]}, axis: [0, 1, 0], theta: 0.8}
      - {name: FL_KFE, type: revolute, actuated: true, origin: {xyz: [0, 0, -0.16]}, axis: [0, 1, 0], theta: -1.6}
      - {name: FL_ANKLE, type: fixed, origin: {xyz: [0, 0, -0.16]}, child: FL_FOOT}
  - name: FR
    convention: urdf
    base: {position: [0, 0, 0.25]}
    joints:
      - {name: FR_HAA, type: revolute, actuated: true, origin: {xyz: [0.19, -0.1, 0]}, axis: [1, 0, 0], theta: 0}
      - {name: FR_HFE, type: revolute, actuated: true, origin: {xyz: [0, -0.06, 0]}, axis: [0, 1, 0], theta: 0.8}
      - {name: FR_KFE, type: revolute, actuated: true, origin: {xyz: [0, 0, -0.16]}, axis: [0, 1, 0], theta: -1.6}
      - {name: FR_ANKLE, type: fixed, origin: {xyz: [0, 0, -0.16]}, child: FR_FOOT}
  - name: HL
    convention: urdf
    base: {position: [0, 0, 0.25]}
    joints:
      - {name: HL_HAA, type: revolute, actuated: true, origin: {xyz: [-0.19, 0.1, 0]}, axis: [1, 0, 0], theta: 0}
      - {name: HL_HFE, type: revolute, actuated: true, origin: {xyz: [0, 0.06, 0]}, axis: [0, 1, 0], theta: -0.8}
      - {name: HL_KFE, type: revolute, actuated: true, origin: {xyz: [0, 0, -0.16]}, axis: [0, 1, 0], theta: 1.6}
      - {name: HL_ANKLE, type: fixed, origin: {xyz: [0, 0, -0.16]}, child: HL_FOOT}
  - name: HR
    convention: urdf
    base: {position: [0, 0, 0.25]}
    joints:
      - {name: HR_HAA, type: revolute, actuated: true, origin: {xyz: [-0.19, -0.1, 0]}, axis: [1, 0, 0], theta: 0}
      - {name: HR_HFE, type: revolute, actuated: true, origin: {xyz: [0, -0.06, 0]}, axis: [0, 1, 0], theta: -0.8}
      - {name: HR_KFE, type: revolute, actuated: true, origin: {xyz: [0, 0, -0.16]}, axis: [0, 1, 0], theta: 1.6}
      - {name: HR_ANKLE, type: fixed, origin: {xyz: [0, 0, -0.16]}, child: HR_FOOT}
contacts:
  - {name: FL, limb: FL, link: FL_FOOT, type: hard_finger, frame: world, normal: [0, 0, -1], friction: 0.6}
  - {name: FR, limb: FR, link: FR_FOOT, type: hard_finger, frame: world, normal: [0, 0, -1], friction: 0.6}
  - {name: HL, limb: HL, link: HL_FOOT, type: hard_finger, frame: world, normal: [0, 0, -1], friction: 0.6}
  - {name: HR, limb: HR, link: HR_FOOT, type: hard_finger, frame: world, normal: [0, 0, -1], friction: 0.6}
