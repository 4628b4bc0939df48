<?xml version="1.0"?>
<robot name="bad_number">
  <link name="base"/>
  <link name="l1"/>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 abc" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
