<?xml version="1.0"?>
<!-- A mobile base on a floating joint below an arm joint. -->
<robot name="floating">
  <link name="world"/>
  <link name="body"/>
  <link name="l1"/>
  <joint name="free" type="floating">
    <parent link="world"/>
    <child link="body"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="body"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
