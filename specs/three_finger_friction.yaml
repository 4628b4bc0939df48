# The three-finger grasp of three_finger_soft.yaml (a ball of radius about 3.9 cm, p at its centre,
# soft fingers with a passive distal joint each) with friction: mu = 0.5, and torsional friction
# mu_t = 0.005 m (a soft pad of a few millimetres), and the ball's weight, 0.5 N, as its load.
#
# What the closure numbers mean (docs/closure.md):
# - force_closure: the three normals point to the centre from 25 deg off their fingers' planes;
#   an internal squeeze lies strictly inside all three cones (margin 0.85: the squeeze loads the
#   48 cone edges nearly evenly), and the cones span every wrench.
# - mechanism_force_closure: the same squeeze can be made with the passive distal joints unloaded
#   (its margin is lower, 0.70: J_p^T t = 0 constrains it).
# - epsilon: the largest ball about 0 in the hull of the 48 edge wrenches (8 edges x 2 torsional
#   signs x 3 fingers), moments divided by the torque scale 0.0386 m (the distance to the
#   contacts), and gws_volume its volume.
# - load: the weight is borne with the distal joints unloaded; the fingers press 4.29 N in all
#   (at most twice the least squeeze that holds, LOAD_SQUEEZE), each force 0.61 inside its cone.
name: three-finger-friction
angle_unit: deg
object:
  position: [0, 0, 0.08]
  load: [0, 0, -0.5, 0, 0, 0]
limbs:
  - name: f1
    base: {position: [0, 0.09, 0]}
    joints:
      - {name: f1_abd, type: revolute, actuated: true, theta: -65, alpha: 90}
      - {name: f1_mcp, type: revolute, actuated: true, theta: 70, a: 0.05}
      - {name: f1_pip, type: revolute, actuated: true, theta: -30, a: 0.04}
      - {name: f1_dip, type: revolute, actuated: false, theta: -20, a: 0.03}
  - name: f2
    base: {position: [-0.0779423, -0.045, 0]}
    joints:
      - {name: f2_abd, type: revolute, actuated: true, theta: 55, alpha: 90}
      - {name: f2_mcp, type: revolute, actuated: true, theta: 70, a: 0.05}
      - {name: f2_pip, type: revolute, actuated: true, theta: -30, a: 0.04}
      - {name: f2_dip, type: revolute, actuated: false, theta: -20, a: 0.03}
  - name: f3
    base: {position: [0.0779423, -0.045, 0]}
    joints:
      - {name: f3_abd, type: revolute, actuated: true, theta: 175, alpha: 90}
      - {name: f3_mcp, type: revolute, actuated: true, theta: 70, a: 0.05}
      - {name: f3_pip, type: revolute, actuated: true, theta: -30, a: 0.04}
      - {name: f3_dip, type: revolute, actuated: false, theta: -20, a: 0.03}
contacts:
  - {name: c1, limb: f1, type: soft_finger, frame: world, normal: [-0.832143, -0.549236, -0.076671], friction: 0.5, torsional_friction: 0.005}
  - {name: c2, limb: f2, type: soft_finger, frame: world, normal: [0.891723, -0.446039, -0.076671], friction: 0.5, torsional_friction: 0.005}
  - {name: c3, limb: f3, type: soft_finger, frame: world, normal: [-0.059581, 0.995275, -0.076671], friction: 0.5, torsional_friction: 0.005}
weights:
  Wu: [1, 1, 1, 0.0016, 0.0016, 0.0016]
  Ww: [1, 1, 1, 625, 625, 625]
