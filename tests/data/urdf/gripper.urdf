<?xml version="1.0"?>
<!-- A two-finger gripper: the right finger mimics the left one, the right knuckle mimics the left
     knuckle with a multiplier and an offset, and a slider follows the left knuckle (metres per radian). -->
<robot name="gripper">
  <link name="palm"/>
  <link name="finger_l"/>
  <link name="finger_r"/>
  <link name="knuckle_l"/>
  <link name="knuckle_r"/>
  <link name="slider"/>
  <link name="pad_r"/>

  <joint name="finger_l_joint" type="prismatic">
    <origin xyz="0 0 0.06"/>
    <parent link="palm"/>
    <child link="finger_l"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <joint name="finger_r_joint" type="prismatic">
    <origin xyz="0 0 0.06"/>
    <parent link="palm"/>
    <child link="finger_r"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="finger_l_joint"/>
  </joint>
  <joint name="pad_r_joint" type="fixed">
    <origin xyz="0 -0.01 0.03" rpy="0 0 3.141592653589793"/>
    <parent link="finger_r"/>
    <child link="pad_r"/>
  </joint>
  <joint name="knuckle_l_joint" type="revolute">
    <origin xyz="0.02 0.01 0.04" rpy="0.1 0 0"/>
    <parent link="palm"/>
    <child link="knuckle_l"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.8" effort="2" velocity="1"/>
  </joint>
  <joint name="knuckle_r_joint" type="revolute">
    <origin xyz="0.02 -0.01 0.04" rpy="-0.1 0 0"/>
    <parent link="palm"/>
    <child link="knuckle_r"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.5" effort="2" velocity="1"/>
    <mimic joint="knuckle_l_joint" multiplier="-1.5" offset="0.2"/>
  </joint>
  <joint name="slider_joint" type="prismatic">
    <origin xyz="0 0 0.02"/>
    <parent link="knuckle_r"/>
    <child link="slider"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.01" effort="5" velocity="0.05"/>
    <mimic joint="knuckle_l_joint" multiplier="0.01" offset="0.001"/>
  </joint>
</robot>
