# A slider-crank (the piston of an engine or compressor): planar revolute and prismatic
# joint-contacts.
#
# Crank of 0.1 m at 50 deg (actuated), connecting rod of 0.3 m (its joint at the crank pin is
# passive), the slider as the object, p at its wrist pin on the x axis (metres, degrees). The rod
# meets the slider at the wrist pin, a planar `revolute` joint-contact (two force components); the
# slider slides on the ground rail, a planar `prismatic` joint-contact with link 0 of the limb
# (the ground) along x (the normal force and the moment).
#
# What the numbers mean (q_a = 1, q_p = 1, t = 4, d = 3):
# - dof 1 = coordinated 1 (x22): the crank, the rod joint and the slider move together.
# - internal_forces 1: the wrist pin can press the slider onto the rail with no net wrench, but
#   that force would turn the passive rod joint: equilibrium_internal 0.
# - structural 2: the rail's normal force and moment load no joint: the 2 infinite passive force
#   eigenvalues (a vertical load or a moment on the slider is taken by the rail alone).
# Expected: kinematic 0.008757 = x_dot^2 per (rad/s)^2, with the textbook x_dot = -r w sin(theta)
# (1 + r cos(theta) / sqrt(l^2 - r^2 sin^2(theta))) = -0.09358 m/s per rad/s (the test); active
# and passive force 114.2 = 1 / 0.008757: 10.69 N on the piston per N m on the crank.
name: slider-crank
planar: true
angle_unit: deg
object:
  position: [0.354334, 0]
limbs:
  - name: crank
    base: {position: [0, 0]}
    joints:
      - {name: crank, type: revolute, actuated: true, theta: 50, a: 0.1}
      - {name: rod, type: revolute, actuated: false, theta: -64.794216, a: 0.3}
contacts:
  - {name: wrist_pin, limb: crank, type: revolute}
  - {name: rail, limb: crank, link: 0, type: prismatic, frame: world, position: [0.354334, 0], axis: [1, 0]}
