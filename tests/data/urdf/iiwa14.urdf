<?xml version="1.0"?>
<!-- The kinematics of a KUKA LBR iiwa 14 R820 (joints and links only), written for the tests from its
     published standard DH table (d1 = 0.36, d3 = 0.42, d5 = 0.4, d7 = 0.126 m, alternating twists of 90 deg)
     and joint limits: each DH row's part after the motion, Tz(d) Rx(alpha), is the next joint's origin. -->
<robot name="iiwa14">
  <link name="iiwa_link_0"/>
  <link name="iiwa_link_1"/>
  <link name="iiwa_link_2"/>
  <link name="iiwa_link_3"/>
  <link name="iiwa_link_4"/>
  <link name="iiwa_link_5"/>
  <link name="iiwa_link_6"/>
  <link name="iiwa_link_7"/>
  <link name="iiwa_flange"/>
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0.0" rpy="0.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.4835298641951802"/>
  </joint>
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.36" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.4835298641951802"/>
  </joint>
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.7453292519943295"/>
  </joint>
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.42" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.3089969389957472"/>
  </joint>
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.2689280275926285"/>
  </joint>
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.4" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.356194490192345"/>
  </joint>
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="2.356194490192345"/>
  </joint>
  <joint name="iiwa_flange_joint" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_flange"/>
    <origin xyz="0 0 0.126" rpy="0 0 0"/>
  </joint>
</robot>
