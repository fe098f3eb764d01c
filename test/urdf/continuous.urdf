<?xml version="1.0"?>
<!-- Continuous joints (revolute without position limits), one about a tilted axis. -->
<robot name="continuous">
  <link name="base"/>
  <link name="wheel_carrier">
    <inertial>
      <origin xyz="0.1 0.0 0.05"/>
      <mass value="1.8"/>
      <inertia ixx="0.01" ixy="0.0" ixz="0.002" iyy="0.012" iyz="0.0" izz="0.008"/>
    </inertial>
  </link>
  <link name="rotor">
    <inertial>
      <origin xyz="0.0 0.03 0.2" rpy="0.1 0.2 0.3"/>
      <mass value="0.9"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0.0" iyy="0.003" iyz="0.0002" izz="0.004"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0.15 0.0 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0005" ixy="0.0" ixz="0.0" iyy="0.004" iyz="0.0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="base"/>
    <child link="wheel_carrier"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="tilted_spin" type="continuous">
    <parent link="wheel_carrier"/>
    <child link="rotor"/>
    <origin xyz="0.2 0 0.1" rpy="0 0.3 0"/>
    <axis xyz="0 0.6 0.8"/>
  </joint>
  <joint name="hinge" type="revolute">
    <parent link="rotor"/>
    <child link="arm"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" lower="-2" upper="2" velocity="1"/>
  </joint>
</robot>
