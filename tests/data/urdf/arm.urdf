<?xml version="1.0"?>
<!-- A three-joint arm: a continuous joint about a non-unit axis (its position limits are not
     read), a revolute one about the default axis, a fixed mount in the middle, a prismatic joint,
     and a fixed tool joint at the end. A camera hangs off the base on a floating joint, which is
     not on the chain. The meshes are package:// paths that exist nowhere. -->
<robot name="arm">
  <link name="base">
    <visual>
      <geometry><mesh filename="package://no_such_package/meshes/base.stl"/></geometry>
    </visual>
  </link>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l2_mount"/>
  <link name="l3"/>
  <link name="tool"/>
  <link name="camera"/>

  <joint name="j1" type="continuous">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="40" velocity="2.5"/>
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0.05 0 0.2" rpy="-1.5707963267948966 0.3 0.1"/>
    <parent link="l1"/>
    <child link="l2"/>
    <limit lower="-2" upper="2.5" effort="30" velocity="0"/>
  </joint>
  <joint name="mount" type="fixed">
    <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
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
    <origin xyz="0 0 1e-05" rpy="3.141592653589793 0 -0.7853981633974483"/>
    <parent link="l3"/>
    <child link="tool"/>
  </joint>
  <joint name="camera_joint" type="floating">
    <parent link="base"/>
    <child link="camera"/>
  </joint>
</robot>
