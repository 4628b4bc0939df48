# A planar two-link arm (l1 = 1, l2 = 0.7) holding the object rigidly at its tip, the reference
# point p at the tip: the example of manip design (docs/design.md), whose global conditioning
# index over l2 has the closed form of Gosselin and Angeles (1991):
#   manip design specs/two_link_design.yaml --param A.j2.a=0.5:1:3 --task translation \
#     --vary j1=0:6.283185307179586:33 --vary j2=0:3.141592653589793:65
# Joint angles 0.3 and 1.2 rad, p at the tip; each design carries p along to its own tip (p keeps
# its place on the object, welded to the tip). The translational rows of the tip Jacobian J_t give
# eig(J_t J_tᵀ) = 2.302, 0.1849 (--task translation); all three rows (vx, vy, wz) 4.143, 0.3441.
name: two-link
planar: true
object:
  position: [1.004852530292998, 0.9937666972841777]
limbs:
  - name: A
    joints:
      - {name: j1, type: revolute, actuated: true, theta: 0.3, a: 1.0}
      - {name: j2, type: revolute, actuated: true, theta: 1.2, a: 0.7}
contacts:
  - {name: tip, limb: A, type: complete}
