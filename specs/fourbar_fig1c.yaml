# Four-bar linkage of Bicchi & Prattichizzo (ICRA 1998), Fig. 1(c)-(d): the only actuated joint
# is j2, in the middle of the chain (crank-coupler); j1, j3 and j4 are passive.
#
# The linkage of fourbar_fig1b.yaml (metres, degrees: pivots (0, 0) and (2, 0), crank 1 at 60 deg,
# rocker 1.5 at 100 deg, the coupler j2-j3 as the object, p at its midpoint). An actuated joint
# next to the object cannot be a contact, so model (b) does not apply: the paper's (d) does, two
# two-joint fingers (j1, j2 and j4, j3) welded to the coupler by planar complete-constraint
# contacts, three of the four joints passive.
#
# What the numbers mean (q_a = 1, q_p = 3, t = 6, d = 3):
# - dof 1 = coordinated 1 = all_coordinated (x22): the motion needs the actuator, the passive
#   joints and the object; one actuator for one motion, no redundancy, no indeterminacy.
# - internal_forces 3 but equilibrium_internal 0: the squeeze along the coupler, balanced at the
#   actuated j2 in fig1b/fig1d, would now turn the passive ground joint j1; nothing is left for the
#   active force index to waste (no zero eigenvalue).
# - structural 2: forces along the crank and along the rocker, through both of their joints, load
#   no joint: two infinite passive force eigenvalues.
# Expected: kinematic 0.3585 (per (rad/s)^2 of j2's rate, the coupler's rate relative to the
# crank: the closed form in the test); active force 2.789 = 1 / 0.3585; passive force 2.789 and
# two infinite. One middle actuator instead of both cranks: about half the index (0.6877 there).
name: fourbar-fig1c
planar: true
angle_unit: deg
object:
  position: [1.119764, 1.171619]
limbs:
  - name: A
    base: {position: [0, 0]}
    joints:
      - {name: j1, type: revolute, actuated: false, theta: 60, a: 1.0}
      - {name: j2, type: revolute, actuated: true, theta: 0}
  - name: B
    base: {position: [2, 0]}
    joints:
      - {name: j4, type: revolute, actuated: false, theta: 100, a: 1.5}
      - {name: j3, type: revolute, actuated: false, theta: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, type: complete}
