<?xml version='1.0' encoding='utf-8'?>
<robot name="tri_arm">
  <!--
  tri_arm: made by spacerobot mount (spacerobot.mount); do not edit, re-run the command in the README instead.
  satellite: box 'satellite', 300 kg, size (1.2, 1.2, 1) m, solid box
  arm1_: example-robot-data 'ur5', xyz (0.6, 0, 0) m, rpy (0, 1.5708, 0) rad on satellite; 6 DOF; end-effector arm1_ee at arm1_tool0; fixed joints: none
  arm2_: example-robot-data 'panda', xyz (0, 0.6, 0) m, rpy (-1.5708, 0, 0) rad on satellite; 7 DOF; end-effector arm2_ee at arm2_panda_hand_tcp; fixed joints: panda_finger_joint1, panda_finger_joint2
  arm3_: example-robot-data 'so100', xyz (0, -0.6, 0) m, rpy (1.5708, 0, 0) rad on satellite; 5 DOF; end-effector arm3_ee at arm3_gripper; fixed joints: gripper
-->
  <link name="satellite">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="300.0"/>
      <inertia ixx="61.0" ixy="0.0" ixz="0.0" iyy="61.0" iyz="0.0" izz="72.0"/>
    </inertial>
    <visual name="satellite_box">
      <geometry>
        <box size="1.2 1.2 1.0"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="satellite_grey"/>
    </visual>
    <collision name="satellite_box">
      <geometry>
        <box size="1.2 1.2 1.0"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="arm1_base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="4.0"/>
      <inertia ixx="0.00443333156" ixy="0.0" ixz="0.0" iyy="0.00443333156" iyz="0.0" izz="0.0072"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/visual/base.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/collision/base.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm1_shoulder_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267495893" ixy="0.0" ixz="0.0" iyy="0.010267495893" iyz="0.0" izz="0.00666"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/visual/shoulder.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/collision/shoulder.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm1_upper_arm_link">
    <inertial>
      <origin xyz="0.0 0.0 0.28" rpy="0.0 -0.0 0.0"/>
      <mass value="8.393"/>
      <inertia ixx="0.22689067591" ixy="0.0" ixz="0.0" iyy="0.22689067591" iyz="0.0" izz="0.0151074"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/visual/upperarm.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/collision/upperarm.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm1_forearm_link">
    <inertial>
      <origin xyz="0.0 0.0 0.25" rpy="0.0 -0.0 0.0"/>
      <mass value="2.275"/>
      <inertia ixx="0.049443313556" ixy="0.0" ixz="0.0" iyy="0.049443313556" iyz="0.0" izz="0.004095"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/visual/forearm.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/collision/forearm.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm1_wrist_1_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="1.219"/>
      <inertia ixx="0.111172755531" ixy="0.0" ixz="0.0" iyy="0.111172755531" iyz="0.0" izz="0.21942"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/visual/wrist1.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/collision/wrist1.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm1_wrist_2_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="1.219"/>
      <inertia ixx="0.111172755531" ixy="0.0" ixz="0.0" iyy="0.111172755531" iyz="0.0" izz="0.21942"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/visual/wrist2.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/collision/wrist2.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm1_wrist_3_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.1879"/>
      <inertia ixx="0.0171364731454" ixy="0.0" ixz="0.0" iyy="0.0171364731454" iyz="0.0" izz="0.033822"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/visual/wrist3.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/ur_description/meshes/ur5/collision/wrist3.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm1_ee_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
    <collision>
      <geometry>
        <box size="0.01 0.01 0.01"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="arm1_base">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="arm1_tool0">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="arm1_world"/>
  <link name="arm1_ee"/>
  <link name="arm2_panda_link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0.0 -0.0 0.0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link0.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link0.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0.0 -0.0 0.0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link1.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link1.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0.0 -0.0 0.0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link2.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link2.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0.0 -0.0 0.0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link3.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link3.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0.0 -0.0 0.0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link4.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link4.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0.0 -0.0 0.0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link5.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link5.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0.0 -0.0 0.0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link6.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link6.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0.0 -0.0 0.0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link7.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link7.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_link8">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="arm2_panda_hand">
    <inertial>
      <origin xyz="-0.01 0.0 0.03" rpy="0.0 -0.0 0.0"/>
      <mass value="0.73"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.0025" iyz="0.0" izz="0.0017"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/hand.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/hand.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm2_panda_hand_tcp">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="arm2_panda_leftfinger">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.015"/>
      <inertia ixx="2.3749999999999997e-06" ixy="0.0" ixz="0.0" iyy="2.3749999999999997e-06" iyz="0.0" izz="7.5e-07"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/finger.dae"/>
      </geometry>
    </visual>
    <collision>
      <geometry>
        <box size="0.022 0.015 0.02"/>
      </geometry>
      <origin xyz="0.0 0.0185 0.011" rpy="0.0 -0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.022 0.0088 0.0038"/>
      </geometry>
      <origin xyz="0.0 0.0068 0.0022" rpy="0.0 -0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.0175 0.007 0.0235"/>
      </geometry>
      <origin xyz="0.0 0.0159 0.02835" rpy="0.5235987755982988 -0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.0175 0.0152 0.0185"/>
      </geometry>
      <origin xyz="0.0 0.00758 0.04525" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="arm2_panda_rightfinger">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.015"/>
      <inertia ixx="2.3749999999999997e-06" ixy="0.0" ixz="0.0" iyy="2.3749999999999997e-06" iyz="0.0" izz="7.5e-07"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/finger.dae"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 3.141592653589793"/>
    </visual>
    <collision>
      <geometry>
        <box size="0.022 0.015 0.02"/>
      </geometry>
      <origin xyz="0.0 -0.0185 0.011" rpy="0.0 -0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.022 0.0088 0.0038"/>
      </geometry>
      <origin xyz="0.0 -0.0068 0.0022" rpy="0.0 -0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.0175 0.007 0.0235"/>
      </geometry>
      <origin xyz="0.0 -0.0159 0.02835" rpy="-0.5235987755982988 -0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.0175 0.0152 0.0185"/>
      </geometry>
      <origin xyz="0.0 -0.00758 0.04525" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="arm2_ee"/>
  <link name="arm3_base">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0.0" ixz="0.0" iyy="0.01" iyz="0.0" izz="0.01"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Base.stl"/>
      </geometry>
      <material name="arm3_3d_printed"/>
    </visual>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Base_Motor.stl"/>
      </geometry>
      <material name="arm3_sts3215"/>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Base.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm3_shoulder">
    <inertial>
      <origin xyz="-9.07886e-05 0.0590972 0.031089" rpy="0.0 -0.0 0.0"/>
      <mass value="0.119226"/>
      <inertia ixx="5.94278e-05" ixy="0.0" ixz="0.0" iyy="5.89975e-05" iyz="0.0" izz="3.13712e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Rotation_Pitch.stl"/>
      </geometry>
      <material name="arm3_3d_printed"/>
    </visual>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Rotation_Pitch_Motor.stl"/>
      </geometry>
      <material name="arm3_sts3215"/>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Rotation_Pitch.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm3_upper_arm">
    <inertial>
      <origin xyz="-1.72052e-05 0.0701802 0.00310545" rpy="0.0 -0.0 0.0"/>
      <mass value="0.162409"/>
      <inertia ixx="0.000213312" ixy="0.0" ixz="0.0" iyy="0.000167164" iyz="0.0" izz="7.01522e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Upper_Arm.stl"/>
      </geometry>
      <material name="arm3_3d_printed"/>
    </visual>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Upper_Arm_Motor.stl"/>
      </geometry>
      <material name="arm3_sts3215"/>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Upper_Arm.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm3_lower_arm">
    <inertial>
      <origin xyz="-0.00339604 0.00137796 0.0768007" rpy="0.0 -0.0 0.0"/>
      <mass value="0.147968"/>
      <inertia ixx="0.000138803" ixy="0.0" ixz="0.0" iyy="0.000107748" iyz="0.0" izz="4.84242e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Lower_Arm.stl"/>
      </geometry>
      <material name="arm3_3d_printed"/>
    </visual>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Lower_Arm_Motor.stl"/>
      </geometry>
      <material name="arm3_sts3215"/>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Lower_Arm.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm3_wrist">
    <inertial>
      <origin xyz="-0.00852653 -0.0352279 -2.34622e-05" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0661321"/>
      <inertia ixx="3.45403e-05" ixy="0.0" ixz="0.0" iyy="2.39041e-05" iyz="0.0" izz="1.94704e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Wrist_Pitch_Roll.stl"/>
      </geometry>
      <material name="arm3_3d_printed"/>
    </visual>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Wrist_Pitch_Roll_Motor.stl"/>
      </geometry>
      <material name="arm3_sts3215"/>
    </visual>
    <collision>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Wrist_Pitch_Roll.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="arm3_gripper">
    <inertial>
      <origin xyz="0.00552377 -0.0280167 0.000483583" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0929859"/>
      <inertia ixx="5.03136e-05" ixy="0.0" ixz="0.0" iyy="4.64098e-05" iyz="0.0" izz="2.72961e-05"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Fixed_Jaw.stl"/>
      </geometry>
      <material name="arm3_3d_printed"/>
    </visual>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Fixed_Jaw_Motor.stl"/>
      </geometry>
      <material name="arm3_sts3215"/>
    </visual>
  </link>
  <link name="arm3_jaw">
    <inertial>
      <origin xyz="-0.00161745 -0.0303473 0.000449646" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0202444"/>
      <inertia ixx="1.11265e-05" ixy="0.0" ixz="0.0" iyy="8.99651e-06" iyz="0.0" izz="2.99548e-06"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://example-robot-data/robots/so_arm_description/meshes/so100/Moving_Jaw.stl"/>
      </geometry>
      <material name="arm3_3d_printed"/>
    </visual>
  </link>
  <link name="arm3_ee"/>
  <joint name="arm1_shoulder_pan_joint" type="revolute">
    <parent link="arm1_base_link"/>
    <child link="arm1_shoulder_link"/>
    <origin xyz="0.0 0.0 0.089159" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="150.0" velocity="3.15" lower="-6.28318530718" upper="6.28318530718"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="arm1_shoulder_lift_joint" type="revolute">
    <parent link="arm1_shoulder_link"/>
    <child link="arm1_upper_arm_link"/>
    <origin xyz="0.0 0.13585 0.0" rpy="0.0 1.57079632679 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="150.0" velocity="3.15" lower="-6.28318530718" upper="6.28318530718"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="arm1_elbow_joint" type="revolute">
    <parent link="arm1_upper_arm_link"/>
    <child link="arm1_forearm_link"/>
    <origin xyz="0.0 -0.1197 0.425" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="150.0" velocity="3.15" lower="-3.14159265359" upper="3.14159265359"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="arm1_wrist_1_joint" type="revolute">
    <parent link="arm1_forearm_link"/>
    <child link="arm1_wrist_1_link"/>
    <origin xyz="0.0 0.0 0.39225" rpy="0.0 1.57079632679 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="28.0" velocity="3.2" lower="-6.28318530718" upper="6.28318530718"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="arm1_wrist_2_joint" type="revolute">
    <parent link="arm1_wrist_1_link"/>
    <child link="arm1_wrist_2_link"/>
    <origin xyz="0.0 0.093 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="28.0" velocity="3.2" lower="-6.28318530718" upper="6.28318530718"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="arm1_wrist_3_joint" type="revolute">
    <parent link="arm1_wrist_2_link"/>
    <child link="arm1_wrist_3_link"/>
    <origin xyz="0.0 0.0 0.09465" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="28.0" velocity="3.2" lower="-6.28318530718" upper="6.28318530718"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <joint name="arm1_ee_fixed_joint" type="fixed">
    <parent link="arm1_wrist_3_link"/>
    <child link="arm1_ee_link"/>
    <origin xyz="0.0 0.0823 0.0" rpy="0.0 -0.0 1.57079632679"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm1_base_link-base_fixed_joint" type="fixed">
    <parent link="arm1_base_link"/>
    <child link="arm1_base"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 3.1415926535895866"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm1_wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="arm1_wrist_3_link"/>
    <child link="arm1_tool0"/>
    <origin xyz="0.0 0.0823 0.0" rpy="-1.57079632679 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm1_world_joint" type="fixed">
    <parent link="arm1_world"/>
    <child link="arm1_base_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm1_ee_joint" type="fixed">
    <parent link="arm1_tool0"/>
    <child link="arm1_ee"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="arm1_mount" type="fixed">
    <parent link="satellite"/>
    <child link="arm1_world"/>
    <origin xyz="0.6 0.0 0.0" rpy="3.141592653589793 1.5707926535897934 3.141592653589793"/>
  </joint>
  <joint name="arm2_panda_joint1" type="revolute">
    <parent link="arm2_panda_link0"/>
    <child link="arm2_panda_link1"/>
    <origin xyz="0.0 0.0 0.333" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="87.0" velocity="2.175" lower="-2.8973" upper="2.8973"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm2_panda_joint2" type="revolute">
    <parent link="arm2_panda_link1"/>
    <child link="arm2_panda_link2"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="87.0" velocity="2.175" lower="-1.7628" upper="1.7628"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm2_panda_joint3" type="revolute">
    <parent link="arm2_panda_link2"/>
    <child link="arm2_panda_link3"/>
    <origin xyz="0.0 -0.316 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="87.0" velocity="2.175" lower="-2.8973" upper="2.8973"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm2_panda_joint4" type="revolute">
    <parent link="arm2_panda_link3"/>
    <child link="arm2_panda_link4"/>
    <origin xyz="0.0825 0.0 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="87.0" velocity="2.175" lower="-3.0718" upper="-0.0698"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm2_panda_joint5" type="revolute">
    <parent link="arm2_panda_link4"/>
    <child link="arm2_panda_link5"/>
    <origin xyz="-0.0825 0.384 0.0" rpy="-1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="12.0" velocity="2.61" lower="-2.8973" upper="2.8973"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm2_panda_joint6" type="revolute">
    <parent link="arm2_panda_link5"/>
    <child link="arm2_panda_link6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="12.0" velocity="2.61" lower="-0.0175" upper="3.7525"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm2_panda_joint7" type="revolute">
    <parent link="arm2_panda_link6"/>
    <child link="arm2_panda_link7"/>
    <origin xyz="0.088 0.0 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="12.0" velocity="2.61" lower="-2.8973" upper="2.8973"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm2_panda_joint8" type="fixed">
    <parent link="arm2_panda_link7"/>
    <child link="arm2_panda_link8"/>
    <origin xyz="0.0 0.0 0.107" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm2_panda_hand_joint" type="fixed">
    <parent link="arm2_panda_link8"/>
    <child link="arm2_panda_hand"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 -0.7853981633974483"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm2_panda_hand_tcp_joint" type="fixed">
    <parent link="arm2_panda_hand"/>
    <child link="arm2_panda_hand_tcp"/>
    <origin xyz="0.0 0.0 0.1034" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm2_panda_finger_joint1" type="fixed">
    <parent link="arm2_panda_hand"/>
    <child link="arm2_panda_leftfinger"/>
    <origin xyz="0.0 0.0 0.0584" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="arm2_panda_finger_joint2" type="fixed">
    <parent link="arm2_panda_hand"/>
    <child link="arm2_panda_rightfinger"/>
    <origin xyz="0.0 0.0 0.0584" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="arm2_ee_joint" type="fixed">
    <parent link="arm2_panda_hand_tcp"/>
    <child link="arm2_ee"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="arm2_mount" type="fixed">
    <parent link="satellite"/>
    <child link="arm2_panda_link0"/>
    <origin xyz="0.0 0.6 0.0" rpy="-1.5707999999999998 0.0 0.0"/>
  </joint>
  <joint name="arm3_shoulder_pan" type="revolute">
    <parent link="arm3_base"/>
    <child link="arm3_shoulder"/>
    <origin xyz="0.0 -0.0452 0.0165" rpy="1.57079 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="35.0" velocity="1.0" lower="-2.0" upper="2.0"/>
  </joint>
  <joint name="arm3_shoulder_lift" type="revolute">
    <parent link="arm3_shoulder"/>
    <child link="arm3_upper_arm"/>
    <origin xyz="0.0 0.1025 0.0306" rpy="-1.8 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="35.0" velocity="1.0" lower="0.0" upper="3.5"/>
  </joint>
  <joint name="arm3_elbow_flex" type="revolute">
    <parent link="arm3_upper_arm"/>
    <child link="arm3_lower_arm"/>
    <origin xyz="0.0 0.11257 0.028" rpy="1.57079 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="35.0" velocity="1.0" lower="-3.14158" upper="0.0"/>
  </joint>
  <joint name="arm3_wrist_flex" type="revolute">
    <parent link="arm3_lower_arm"/>
    <child link="arm3_wrist"/>
    <origin xyz="0.0 0.0052 0.1349" rpy="-1.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="35.0" velocity="1.0" lower="-2.5" upper="1.2"/>
  </joint>
  <joint name="arm3_wrist_roll" type="revolute">
    <parent link="arm3_wrist"/>
    <child link="arm3_gripper"/>
    <origin xyz="0.0 -0.0601 0.0" rpy="0.0 1.57079 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="35.0" velocity="1.0" lower="-3.14158" upper="3.14158"/>
  </joint>
  <joint name="arm3_gripper" type="fixed">
    <parent link="arm3_gripper"/>
    <child link="arm3_jaw"/>
    <origin xyz="-0.0202 -0.0244 0.0" rpy="3.141592653589793 1.2653589793421356e-05 3.141592653589793"/>
  </joint>
  <joint name="arm3_ee_joint" type="fixed">
    <parent link="arm3_gripper"/>
    <child link="arm3_ee"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="arm3_mount" type="fixed">
    <parent link="satellite"/>
    <child link="arm3_base"/>
    <origin xyz="0.0 -0.6 0.0" rpy="1.5707999999999998 -0.0 0.0"/>
  </joint>
  <material name="satellite_grey">
    <color rgba="0.6 0.6 0.65 1.0"/>
  </material>
  <material name="arm3_3d_printed">
    <color rgba="1.0 0.82 0.12 1.0"/>
  </material>
  <material name="arm3_sts3215">
    <color rgba="0.1 0.1 0.1 1.0"/>
  </material>
</robot>
