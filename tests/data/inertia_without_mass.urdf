<?xml version="1.0"?>
<!-- Bad input for tests/model/test_urdf_checks.py: arm1_link1 has zero mass but a nonzero inertia tensor. -->
<robot name="inertia_without_mass">
  <link name="satellite">
    <inertial>
      <mass value="50.0"/>
      <inertia ixx="2.0" ixy="0" ixz="0" iyy="2.0" iyz="0" izz="2.0"/>
    </inertial>
  </link>
  <joint name="arm1_joint1" type="revolute">
    <parent link="satellite"/>
    <child link="arm1_link1"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="arm1_link1">
    <inertial>
      <origin xyz="0.3 0 0"/>
      <mass value="0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
</robot>
