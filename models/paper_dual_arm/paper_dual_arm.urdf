<?xml version="1.0"?>
<!--
  Planar dual-arm space robot of the paper (Section 4, Tables 1-3; Appendix eqs. A1-A15).
  Root link `satellite`: frame at the satellite CoM. Two identical 2-link arms in the x-y
  plane, all joints about z. Zero joint angles = links along the satellite x axis.
  ixx/iyy are our choice (the paper gives only Iz); see README.md.
-->
<robot name="paper_dual_arm">

  <material name="satellite_grey">
    <color rgba="0.6 0.6 0.65 1.0"/>
  </material>
  <material name="arm1_blue">
    <color rgba="0.2 0.4 0.8 1.0"/>
  </material>
  <material name="arm2_orange">
    <color rgba="0.9 0.5 0.1 1.0"/>
  </material>
  <material name="ee_red">
    <color rgba="0.85 0.1 0.1 1.0"/>
  </material>

  <!-- ============================ satellite ============================ -->
  <link name="satellite">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="60.15"/>
      <inertia ixx="2.199" ixy="0" ixz="0" iyy="2.199" iyz="0" izz="2.199"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.842 0.6 0.4"/>
      </geometry>
      <material name="satellite_grey"/>
    </visual>
  </link>

  <!-- ============================== arm 1 ============================== -->
  <joint name="arm1_joint1" type="revolute">
    <parent link="satellite"/>
    <child link="arm1_link1"/>
    <origin xyz="0.421 0.3 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>

  <link name="arm1_link1">
    <inertial>
      <origin xyz="0.313 0 0" rpy="0 0 0"/>
      <mass value="4.5"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.32" iyz="0" izz="0.32"/>
    </inertial>
    <visual>
      <origin xyz="0.3095 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.619 0.06 0.06"/>
      </geometry>
      <material name="arm1_blue"/>
    </visual>
  </link>

  <joint name="arm1_joint2" type="revolute">
    <parent link="arm1_link1"/>
    <child link="arm1_link2"/>
    <origin xyz="0.619 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>

  <link name="arm1_link2">
    <inertial>
      <origin xyz="0.287 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.049" iyz="0" izz="0.049"/>
    </inertial>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.6 0.06 0.06"/>
      </geometry>
      <material name="arm1_blue"/>
    </visual>
  </link>

  <joint name="arm1_ee_joint" type="fixed">
    <parent link="arm1_link2"/>
    <child link="arm1_ee"/>
    <origin xyz="0.6 0 0" rpy="0 0 0"/>
  </joint>

  <link name="arm1_ee">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="ee_red"/>
    </visual>
  </link>

  <!-- ============================== arm 2 ============================== -->
  <joint name="arm2_joint1" type="revolute">
    <parent link="satellite"/>
    <child link="arm2_link1"/>
    <origin xyz="0.421 -0.3 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>

  <link name="arm2_link1">
    <inertial>
      <origin xyz="0.313 0 0" rpy="0 0 0"/>
      <mass value="4.5"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.32" iyz="0" izz="0.32"/>
    </inertial>
    <visual>
      <origin xyz="0.3095 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.619 0.06 0.06"/>
      </geometry>
      <material name="arm2_orange"/>
    </visual>
  </link>

  <joint name="arm2_joint2" type="revolute">
    <parent link="arm2_link1"/>
    <child link="arm2_link2"/>
    <origin xyz="0.619 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>

  <link name="arm2_link2">
    <inertial>
      <origin xyz="0.287 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.049" iyz="0" izz="0.049"/>
    </inertial>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.6 0.06 0.06"/>
      </geometry>
      <material name="arm2_orange"/>
    </visual>
  </link>

  <joint name="arm2_ee_joint" type="fixed">
    <parent link="arm2_link2"/>
    <child link="arm2_ee"/>
    <origin xyz="0.6 0 0" rpy="0 0 0"/>
  </joint>

  <link name="arm2_ee">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
      <material name="ee_red"/>
    </visual>
  </link>

</robot>
