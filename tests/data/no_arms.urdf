<?xml version="1.0"?>
<!-- A satellite without arms: loads as a rigid body, but is not a space robot. -->
<robot name="no_arms">
  <link name="satellite">
    <inertial>
      <mass value="50.0"/>
      <inertia ixx="2.0" ixy="0" ixz="0" iyy="2.0" iyz="0" izz="2.0"/>
    </inertial>
  </link>
</robot>
