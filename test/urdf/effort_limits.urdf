<?xml version="1.0"?>
<!-- Effort limits: a value, none (continuous joint without <limit>), effort="0" (URDF for no
     limit) and a fractional value. -->
<robot name="effort_limits">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 -0.05"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0 0.04 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="limited" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit effort="120" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="unlimited" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="zero_effort" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" lower="-0.1" upper="0.1" velocity="0.5"/>
  </joint>
  <joint name="small" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 -0.1"/>
    <axis xyz="1 0 0"/>
    <limit effort="7.5" lower="-3" upper="3" velocity="2"/>
  </joint>
</robot>
