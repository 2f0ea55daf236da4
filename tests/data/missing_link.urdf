<?xml version="1.0"?>
<!-- Bad input for tests/test_errors.py: well-formed XML, but joint arm1_joint2 names a
     parent link 'arm1_linkX' that the file does not define. -->
<robot name="missing_link">
  <link name="satellite">
    <inertial>
      <mass value="60.15"/>
      <inertia ixx="2.199" ixy="0" ixz="0" iyy="2.199" iyz="0" izz="2.199"/>
    </inertial>
  </link>
  <joint name="arm1_joint1" type="revolute">
    <parent link="satellite"/>
    <child link="arm1_link1"/>
    <origin xyz="0.421 0.3 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="arm1_link1">
    <inertial>
      <origin xyz="0.313 0 0"/>
      <mass value="4.5"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.32" iyz="0" izz="0.32"/>
    </inertial>
  </link>
  <joint name="arm1_joint2" type="revolute">
    <parent link="arm1_linkX"/>
    <child link="arm1_link2"/>
    <origin xyz="0.619 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="arm1_link2">
    <inertial>
      <origin xyz="0.287 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.049" iyz="0" izz="0.049"/>
    </inertial>
  </link>
</robot>
