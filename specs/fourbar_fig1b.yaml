# Four-bar linkage of Bicchi & Prattichizzo (ICRA 1998), Fig. 1(a)-(b): ground joints j1 and j4
# actuated, middle joints j2 and j3 passive, modelled as two one-joint fingers holding the coupler.
#
# Linkage (metres, degrees): ground pivots j1 (0, 0) and j4 (2, 0); crank j1-j2 of length 1 at
# 60 deg; rocker j4-j3 of length 1.5 at 100 deg; the coupler j2-j3 (from (0.5, 0.866) to
# (1.740, 1.477), length 1.382) is the reference member, the "object", with p at its midpoint.
#
# Modelling (b): the two cranks are the fingers; the passive middle joints are not joints of the
# fingers but the contacts themselves, "bilateral soft-finger" contacts that pass both force
# components and no moment. In a planar file a soft finger transmits I2 only (the rotation about z
# lies in its contact plane), the selector of a planar `revolute` joint-contact: a soft finger here
# IS a pin, and writing `type: revolute` gives identical results (tests/test_examples.py).
# The same linkage and actuation modelled as Fig. 1(c)/(d) is fourbar_fig1d.yaml.
#
# What the numbers mean (q_a = 2, q_p = 0, t = 4 contact components, d = 3):
# - dof 1 = coordinated 1: the linkage has one motion; two actuators for one motion, so neither
#   redundancy nor indeterminacy (lock either crank and everything stops). With no passive joint in
#   the model the motion counts as actuated-object coordinated (x23 = 1); in fig1d, where the pins
#   are joints, the same motion is x22 (it needs the passive joints).
# - internal_forces 1 (= equilibrium_internal): the pins can squeeze or stretch the coupler along
#   j2-j3 with no wrench on it; the cranks feel it, so one pair of torques only squeezes the
#   coupler: the zero eigenvalue of the active force index.
# - structural 2: a pin force along a crank runs through its ground pivot and loads no actuator.
#   The wrenches of these two forces are resisted by the structure alone: the two infinite passive
#   force eigenvalues.
# Expected: kinematic 0.6877 ((m/s)^2 + (rad/s)^2 of the coupler per (rad/s)^2 of the two cranks;
# the four-bar velocity closed form in the test); active force 1.454 and 0; passive force 1.454 and
# two infinite; 1.454 = 1 / 0.6877, the duality of section 4.3 with identity weights.
name: fourbar-fig1b
planar: true
angle_unit: deg
object:
  position: [1.119764, 1.171619]
limbs:
  - name: A
    base: {position: [0, 0]}
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 60, a: 1.0}
  - name: B
    base: {position: [2, 0]}
    joints:
      - {name: j4, type: revolute, actuated: true, theta: 100, a: 1.5}
contacts:
  - {name: j2, limb: A, type: soft_finger}
  - {name: j3, limb: B, type: soft_finger}
