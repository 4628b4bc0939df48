# Four-bar linkage of Bicchi & Prattichizzo (ICRA 1998), Fig. 1(c)-(d) modelling, with the
# actuation of Fig. 1(a): ground joints j1 and j4 actuated, middle joints j2 and j3 passive.
#
# The linkage of fourbar_fig1b.yaml (metres, degrees: pivots (0, 0) and (2, 0), crank 1 at 60 deg,
# rocker 1.5 at 100 deg, the coupler j2-j3 as the object, p at its midpoint), now as two two-joint
# fingers: crank + pin j2 and rocker + pin j3, each welded to the coupler at its pin by a planar
# complete-constraint contact (both forces and the moment). The angle of the stub after a pin
# (theta of j2, j3) is immaterial: it has no length, and a complete contact has no direction.
#
# Both modellings give the same motions and the same six indices (tests/test_examples.py):
# - dof 1 = coordinated 1, no redundancy, no indeterminacy, as in fig1b; but here the passive
#   joints are in the model and the motion needs them: all_coordinated (x22) = 1 where fig1b has
#   actuated_object_coordinated (x23) = 1.
# What differs, and why:
# - t = 6 (two welds of 3 components) against 4, q_p = 2 against 0;
# - internal_forces 3 against 1: besides the squeeze along the coupler, the welds can exert
#   opposite moments (and a moment balancing a force couple) on the coupler. Those would turn the
#   passive pins, so they are not in equilibrium: equilibrium_internal = 1, as in fig1b, and the
#   equilibrium forces T = ker J_p^T have dimension 6 - 2 = 4, the t of fig1b. The pins remove
#   exactly what the welds add, so the force indices agree.
# - structural 2 (forces along crank and rocker through both of their joints), as in fig1b.
# Expected: kinematic 0.6877; active force 1.454 and 0; passive force 1.454 and two infinite.
name: fourbar-fig1d
planar: true
angle_unit: deg
object:
  position: [1.119764, 1.171619]
limbs:
  - name: A
    base: {position: [0, 0]}
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 60, a: 1.0}
      - {name: j2, type: revolute, actuated: false, theta: 0}
  - name: B
    base: {position: [2, 0]}
    joints:
      - {name: j4, type: revolute, actuated: true, theta: 100, a: 1.5}
      - {name: j3, type: revolute, actuated: false, theta: 0}
contacts:
  - {name: cA, limb: A, type: complete}
  - {name: cB, limb: B, type: complete}
