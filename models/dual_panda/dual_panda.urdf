<?xml version='1.0' encoding='utf-8'?>
<robot name="dual_panda">
  <!--
  dual_panda: made by spacerobot mount (spacerobot.mount); do not edit, re-run the command in the README instead.
  satellite: box 'satellite', 250 kg, size (1.2, 1, 1) m, solid box
  arm1_: example-robot-data 'panda', xyz (0.6, 0.25, 0) m, rpy (0, 1.5708, 0.25) rad on satellite; 7 DOF; end-effector arm1_ee at arm1_panda_hand_tcp; fixed joints: panda_finger_joint1, panda_finger_joint2
  arm2_: example-robot-data 'panda', xyz (0.6, -0.25, 0) m, rpy (0, 1.5708, -0.25) rad on satellite; 7 DOF; end-effector arm2_ee at arm2_panda_hand_tcp; fixed joints: panda_finger_joint1, panda_finger_joint2
-->
  <link name="satellite">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="250.0"/>
      <inertia ixx="41.666666666666664" ixy="0.0" ixz="0.0" iyy="50.833333333333336" iyz="0.0" izz="50.833333333333336"/>
    </inertial>
    <visual name="satellite_box">
      <geometry>
        <box size="1.2 1.0 1.0"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <material name="satellite_grey"/>
    </visual>
    <collision name="satellite_box">
      <geometry>
        <box size="1.2 1.0 1.0"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    </collision>
  </link>
  <link name="arm1_panda_link0">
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
  <link name="arm1_panda_link1">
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
  <link name="arm1_panda_link2">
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
  <link name="arm1_panda_link3">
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
  <link name="arm1_panda_link4">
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
  <link name="arm1_panda_link5">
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
  <link name="arm1_panda_link6">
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
  <link name="arm1_panda_link7">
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
  <link name="arm1_panda_link8">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="arm1_panda_hand">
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
  <link name="arm1_panda_hand_tcp">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="arm1_panda_leftfinger">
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
  <link name="arm1_panda_rightfinger">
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
  <joint name="arm1_panda_joint1" type="revolute">
    <parent link="arm1_panda_link0"/>
    <child link="arm1_panda_link1"/>
    <origin xyz="0.0 0.0 0.333" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="87.0" velocity="2.175" lower="-2.8973" upper="2.8973"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm1_panda_joint2" type="revolute">
    <parent link="arm1_panda_link1"/>
    <child link="arm1_panda_link2"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="87.0" velocity="2.175" lower="-1.7628" upper="1.7628"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm1_panda_joint3" type="revolute">
    <parent link="arm1_panda_link2"/>
    <child link="arm1_panda_link3"/>
    <origin xyz="0.0 -0.316 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="87.0" velocity="2.175" lower="-2.8973" upper="2.8973"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm1_panda_joint4" type="revolute">
    <parent link="arm1_panda_link3"/>
    <child link="arm1_panda_link4"/>
    <origin xyz="0.0825 0.0 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="87.0" velocity="2.175" lower="-3.0718" upper="-0.0698"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm1_panda_joint5" type="revolute">
    <parent link="arm1_panda_link4"/>
    <child link="arm1_panda_link5"/>
    <origin xyz="-0.0825 0.384 0.0" rpy="-1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="12.0" velocity="2.61" lower="-2.8973" upper="2.8973"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm1_panda_joint6" type="revolute">
    <parent link="arm1_panda_link5"/>
    <child link="arm1_panda_link6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="12.0" velocity="2.61" lower="-0.0175" upper="3.7525"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm1_panda_joint7" type="revolute">
    <parent link="arm1_panda_link6"/>
    <child link="arm1_panda_link7"/>
    <origin xyz="0.088 0.0 0.0" rpy="1.5707963267948966 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="12.0" velocity="2.61" lower="-2.8973" upper="2.8973"/>
    <dynamics damping="0.003" friction="0.0"/>
  </joint>
  <joint name="arm1_panda_joint8" type="fixed">
    <parent link="arm1_panda_link7"/>
    <child link="arm1_panda_link8"/>
    <origin xyz="0.0 0.0 0.107" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm1_panda_hand_joint" type="fixed">
    <parent link="arm1_panda_link8"/>
    <child link="arm1_panda_hand"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 -0.7853981633974483"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm1_panda_hand_tcp_joint" type="fixed">
    <parent link="arm1_panda_hand"/>
    <child link="arm1_panda_hand_tcp"/>
    <origin xyz="0.0 0.0 0.1034" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="arm1_panda_finger_joint1" type="fixed">
    <parent link="arm1_panda_hand"/>
    <child link="arm1_panda_leftfinger"/>
    <origin xyz="0.0 0.0 0.0584" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="arm1_panda_finger_joint2" type="fixed">
    <parent link="arm1_panda_hand"/>
    <child link="arm1_panda_rightfinger"/>
    <origin xyz="0.0 0.0 0.0584" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="arm1_ee_joint" type="fixed">
    <parent link="arm1_panda_hand_tcp"/>
    <child link="arm1_ee"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="arm1_mount" type="fixed">
    <parent link="satellite"/>
    <child link="arm1_panda_link0"/>
    <origin xyz="0.6 0.25 0.0" rpy="3.1415926535860152 1.5707926535897934 -2.891592653593574"/>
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
    <origin xyz="0.6 -0.25 0.0" rpy="-3.1415926535860152 1.5707926535897934 2.891592653593574"/>
  </joint>
  <material name="satellite_grey">
    <color rgba="0.6 0.6 0.65 1.0"/>
  </material>
</robot>
