# The Stewart platform with every length times 1e-128 and identity weights: kinematic eigenvalues
# from 2.4e256 down to 1.7e240 and 0.0, with "zero: 0" and no warning: all but the first three are round-off.
name: stewart
object:
  position: [6.0e-130, -4.0e-130, 9.5e-129]
limbs:
- name: leg0
  base:
    matrix:
    - [0.8403534902205301, -0.25627323115516454, 0.4776296080306005, 9.585105980170269e-129]
    - [0.288614777663843, 0.9574270416376716, 0.0059135484260068255, -2.8505689517891287e-129]
    - [-0.45881098677802384, 0.1328814920680373, 0.8785413977027765, 1.6723745310037245e-130]
    - [0.0, 0.0, 0.0, 1.0]
  joints:
  - {name: s0x, type: revolute, actuated: false, theta: 2.9524285297721535, alpha: -1.5707963267948966}
  - {name: s0y, type: revolute, actuated: false, theta: 0.9040404280234388, alpha: 1.5707963267948966}
  - {name: s0z, type: revolute, actuated: false, theta: -1.6487568600564488}
  - {name: l0, type: prismatic, actuated: true, d: 1.0050376198860343e-128, theta: -1.1990022905326474}
- name: leg1
  base:
    position: [9.705060416733663e-129, 2.4107679912321343e-129, -4.04102064405888e-130]
    rpy: [0.44826413447551416, -0.5936816345213103, 0.38547410205931953]
  joints:
  - {name: s1x, type: revolute, actuated: false, theta: 1.309388166418494, alpha: -1.5707963267948966}
  - {name: s1y, type: revolute, actuated: false, theta: 0.8038303168090489, alpha: 1.5707963267948966}
  - {name: s1z, type: revolute, actuated: false, theta: 1.7824165725122771}
  - {name: l1, type: prismatic, actuated: true, d: 1.236537288333543e-128, theta: -0.19239028293767557}
- name: leg2
  base:
    matrix:
    - [0.9234156556821383, 0.34075989604442614, -0.1765962063265189, -2.8742368613307902e-129]
    - [-0.2797442165353282, 0.9125978687158013, 0.29817495423058704, 9.578035417817546e-129]
    - [0.26276738792354337, -0.2259376534869059, 0.9380327694599314, -5.816033383218719e-131]
    - [0.0, 0.0, 0.0, 1.0]
  joints:
  - {name: s2x, type: revolute, actuated: false, theta: -0.5820352234404714, alpha: -1.5707963267948966}
  - {name: s2y, type: revolute, actuated: false, theta: 0.8338886018492715, alpha: 1.5707963267948966}
  - {name: s2z, type: revolute, actuated: false, theta: -0.32954216470412057}
  - {name: l2, type: prismatic, actuated: true, d: 1.173343660552683e-128, theta: 0.027289553747719797}
- name: leg3
  base:
    position: [-7.194593921718957e-129, 6.945345081532281e-129, 3.864799193275177e-130]
    rpy: [0.06419682248939096, 0.5946003401212713, 0.3511943030565037]
  joints:
  - {name: s3x, type: revolute, actuated: false, theta: -2.243481932425678, alpha: -1.5707963267948966}
  - {name: s3y, type: revolute, actuated: false, theta: 0.8876767721297404, alpha: 1.5707963267948966}
  - {name: s3z, type: revolute, actuated: false, theta: 0.7330753766469762}
  - {name: l3, type: prismatic, actuated: true, d: 1.1497563329270493e-128, theta: 2.933760886091309}
- name: leg4
  base:
    matrix:
    - [0.9096585255971213, 0.0047839180749065895, -0.4153293644041122, -7.147644256732985e-129]
    - [0.1235994431484908, 0.9515177022147684, 0.2816686706492402, -6.99365294958164e-129]
    - [0.396540722324775, -0.30755678581325396, 0.8649649004661206, 1.9745349988202212e-130]
    - [0.0, 0.0, 0.0, 1.0]
  joints:
  - {name: s4x, type: revolute, actuated: false, theta: 0.201986762221853, alpha: -1.5707963267948966}
  - {name: s4y, type: revolute, actuated: false, theta: 0.681224680828902, alpha: 1.5707963267948966}
  - {name: s4z, type: revolute, actuated: false, theta: -2.7363479522317}
  - {name: l4, type: prismatic, actuated: true, d: 9.810492527144884e-129, theta: -2.785918327358423}
- name: leg5
  base:
    position: [-2.7493105664739472e-129, -9.614639432088689e-129, -1.735271359298879e-130]
    rpy: [0.017866584325644363, -0.04055276960965304, 0.5006013278314226]
  joints:
  - {name: s5x, type: revolute, actuated: false, theta: 0.08384101470988028, alpha: -1.5707963267948966}
  - {name: s5y, type: revolute, actuated: false, theta: 0.7267410659121932, alpha: 1.5707963267948966}
  - {name: s5z, type: revolute, actuated: false, theta: 0.7753575269460624}
  - {name: l5, type: prismatic, actuated: true, d: 1.1820509331134464e-128, theta: 0.0847058795970832}
contacts:
- {name: c0, limb: leg0, type: spherical}
- {name: c1, limb: leg1, type: spherical}
- {name: c2, limb: leg2, type: spherical}
- {name: c3, limb: leg3, type: spherical}
- {name: c4, limb: leg4, type: spherical}
- {name: c5, limb: leg5, type: spherical}
