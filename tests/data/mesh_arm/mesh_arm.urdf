<?xml version="1.0"?>
<!-- Test robot for the viewer: a satellite (box) with one planar 2-link arm whose links are
     shown with meshes from example-robot-data (a UR5 Collada file and a double-pendulum
     STL), resolved through package:// paths. Not a model of anything. -->
<robot name="mesh_arm">
  <material name="grey"><color rgba="0.6 0.6 0.65 1.0"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.8 1.0"/></material>
  <material name="orange"><color rgba="0.9 0.5 0.1 1.0"/></material>
  <link name="satellite">
    <inertial><mass value="50"/><inertia ixx="2" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/></inertial>
    <visual><geometry><box size="0.6 0.6 0.4"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="arm_joint1" type="revolute">
    <parent link="satellite"/><child link="arm_link1"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="arm_link1">
    <inertial><origin xyz="0.25 0 0"/><mass value="4"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5708 0"/>
      <geometry><mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/visual/wrist3.dae" scale="2 2 2"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0.25 0 0"/>
      <geometry><box size="0.5 0.05 0.05"/></geometry><material name="blue"/>
    </visual>
  </link>
  <joint name="arm_joint2" type="revolute">
    <parent link="arm_link1"/><child link="arm_link2"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="arm_link2">
    <inertial><origin xyz="0.2 0 0"/><mass value="3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5708 0"/>
      <geometry><mesh filename="package://example-robot-data/robots/double_pendulum_description/meshes/link2.stl" scale="1 1 1"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="arm_ee_joint" type="fixed">
    <parent link="arm_link2"/><child link="arm_ee"/><origin xyz="0.4 0 0"/>
  </joint>
  <link name="arm_ee"/>
</robot>
