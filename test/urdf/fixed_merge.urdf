<?xml version="1.0"?>
<!-- Fixed joints everywhere: before the first movable joint (a pure translation, folded
     into j1's origin; the bodies there belong to the fixed base), two in a row between j1 and
     j2 (folded into j2's origin, bracket merged into j1's body), a side branch (camera on
     link1) and two past the last movable joint (flange and tool merged into j2's body). -->
<robot name="fixed_merge">
  <link name="world"/>
  <link name="base">
    <inertial>
      <mass value="5.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="base_sensor">
    <inertial>
      <origin xyz="0.1 0 0.05"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.1 0.0 0.05" rpy="0.2 0.1 -0.3"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="-0.0005" iyy="0.02" iyz="0.0" izz="0.015"/>
    </inertial>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0.02 0.0 0.01"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <link name="bracket">
    <inertial>
      <origin xyz="0.03 0.01 -0.02" rpy="-0.5 0.4 0.7"/>
      <mass value="0.7"/>
      <inertia ixx="0.002" ixy="0.0002" ixz="0.0001" iyy="0.003" iyz="-0.0003" izz="0.004"/>
    </inertial>
  </link>
  <link name="mount"/>
  <link name="link2">
    <inertial>
      <origin xyz="0.0 0.0 0.12"/>
      <mass value="1.5"/>
      <inertia ixx="0.012" ixy="0" ixz="0.0004" iyy="0.012" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="flange">
    <inertial>
      <origin xyz="0.0 0.01 0.02" rpy="0.3 0.0 1.2"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0.00005" ixz="0" iyy="0.0005" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0.03 -0.02 0.08"/>
      <mass value="0.9"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="world_to_base" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0.1 0.2 0.3"/>
  </joint>
  <joint name="base_to_sensor" type="fixed">
    <parent link="base"/>
    <child link="base_sensor"/>
    <origin xyz="0 0.1 0"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.2" rpy="0.1 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="50" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="link1_to_camera" type="fixed">
    <parent link="link1"/>
    <child link="camera"/>
    <origin xyz="0.05 0.05 0.1" rpy="0.0 -0.3 0.0"/>
  </joint>
  <joint name="link1_to_bracket" type="fixed">
    <parent link="link1"/>
    <child link="bracket"/>
    <origin xyz="0.3 0 0" rpy="0 0.6 0"/>
  </joint>
  <joint name="bracket_to_mount" type="fixed">
    <parent link="bracket"/>
    <child link="mount"/>
    <origin xyz="0 0.05 0" rpy="0.2 0 -0.3"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="mount"/>
    <child link="link2"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.4"/>
    <axis xyz="0 1 0"/>
    <limit effort="30" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="link2_to_flange" type="fixed">
    <parent link="link2"/>
    <child link="flange"/>
    <origin xyz="0 0 0.25" rpy="0.3 0.2 0.1"/>
  </joint>
  <joint name="flange_to_tool" type="fixed">
    <parent link="flange"/>
    <child link="tool"/>
    <origin xyz="0 0 0.05" rpy="0 0.5 0"/>
  </joint>
</robot>
