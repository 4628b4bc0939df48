<?xml version="1.0"?>
<!-- The arm of arm.urdf from a macro and properties (the camera left out): xacro expands it to the
     same chain from 'base' to 'tool'. -->
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="quarter" value="${pi / 2}"/>
  <xacro:macro name="plain_link" params="name">
    <link name="${name}"/>
  </xacro:macro>
  <xacro:plain_link name="base"/>
  <xacro:plain_link name="l1"/>
  <xacro:plain_link name="l2"/>
  <xacro:plain_link name="l2_mount"/>
  <xacro:plain_link name="l3"/>
  <xacro:plain_link name="tool"/>

  <joint name="j1" type="continuous">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="40" velocity="2.5"/>
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0.05 0 0.2" rpy="${-quarter} 0.3 0.1"/>
    <parent link="l1"/>
    <child link="l2"/>
    <limit lower="-2" upper="2.5" effort="30" velocity="0"/>
  </joint>
  <joint name="mount" type="fixed">
    <origin xyz="0.3 0 0" rpy="0 ${quarter} 0"/>
    <parent link="l2"/>
    <child link="l2_mount"/>
  </joint>
  <joint name="j3" type="prismatic">
    <origin xyz="0 0.02 0" rpy="0.2 -0.4 2.5"/>
    <parent link="l2_mount"/>
    <child link="l3"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="0" upper="0.25" effort="100" velocity="0.1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0 0 1e-05" rpy="${pi} 0 ${-pi / 4}"/>
    <parent link="l3"/>
    <child link="tool"/>
  </joint>
</robot>
