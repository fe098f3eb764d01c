<?xml version="1.0"?>
<!-- Prismatic joints along -z and along a tilted axis, between revolute joints. -->
<robot name="prismatic">
  <link name="base"/>
  <link name="column">
    <inertial>
      <origin xyz="0.0 0.0 0.4"/>
      <mass value="4.0"/>
      <inertia ixx="0.2" ixy="0.0" ixz="0.0" iyy="0.2" iyz="0.0" izz="0.02"/>
    </inertial>
  </link>
  <link name="slider">
    <inertial>
      <origin xyz="0.05 0.0 -0.1" rpy="0.0 0.2 0.0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0.0" iyy="0.01" iyz="0.0" izz="0.002"/>
    </inertial>
  </link>
  <link name="telescope">
    <inertial>
      <origin xyz="0.1 0.02 0.0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0002" iyy="0.006" iyz="0.0" izz="0.006"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0.0 0.0 0.05"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0.0" ixz="0.0" iyy="0.0003" iyz="0.0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="turn" type="revolute">
    <parent link="base"/>
    <child link="column"/>
    <axis xyz="0 0 1"/>
    <limit effort="200" lower="-3" upper="3" velocity="1"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="column"/>
    <child link="slider"/>
    <origin xyz="0.2 0 0.8"/>
    <axis xyz="0 0 -1"/>
    <limit effort="500" lower="0" upper="0.5" velocity="0.5"/>
  </joint>
  <joint name="reach" type="prismatic">
    <parent link="slider"/>
    <child link="telescope"/>
    <origin xyz="0.1 0 -0.2" rpy="0 0.1 0.2"/>
    <axis xyz="0.36 0.48 0.8"/>
    <limit effort="300" lower="0" upper="0.3" velocity="0.5"/>
  </joint>
  <joint name="twist" type="revolute">
    <parent link="telescope"/>
    <child link="wrist"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="15" lower="-3" upper="3" velocity="2"/>
  </joint>
</robot>
