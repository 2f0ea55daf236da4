<?xml version="1.0"?>
<!-- For tests/model/test_urdf_checks.py: a valid space robot whose arm link references meshes that
     do not exist (a relative path and a package:// path) — a warning, not an error — and a
     point-mass tool on a fixed joint (folded into the link; accepted with a warning). -->
<robot name="missing_mesh">
  <link name="satellite">
    <inertial>
      <mass value="50.0"/>
      <inertia ixx="2.0" ixy="0" ixz="0" iyy="2.5" iyz="0" izz="3.0"/>
    </inertial>
  </link>
  <joint name="arm1_joint1" type="revolute">
    <parent link="satellite"/>
    <child link="arm1_link1"/>
    <origin xyz="0.4 0.1 0" rpy="0.2 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="arm1_link1">
    <inertial>
      <origin xyz="0.3 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
    <visual>
      <geometry><mesh filename="meshes/no_such_link.stl"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="package://no_such_package/meshes/link.stl"/></geometry>
    </collision>
  </link>
  <joint name="arm1_tool_joint" type="fixed">
    <parent link="arm1_link1"/>
    <child link="arm1_tool"/>
    <origin xyz="0.6 0 0"/>
  </joint>
  <link name="arm1_tool">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="arm1_ee_joint" type="fixed">
    <parent link="arm1_tool"/>
    <child link="arm1_ee"/>
    <origin xyz="0.05 0 0"/>
  </joint>
  <link name="arm1_ee"/>
</robot>
