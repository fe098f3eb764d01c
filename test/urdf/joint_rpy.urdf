<?xml version="1.0"?>
<!-- Three revolute joints whose origins are rotated (one at pitch = pi/2, the gimbal-lock
     angle), one about an axis that is not a coordinate axis. -->
<robot name="joint_rpy">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.02 0.15"/>
      <mass value="3.0"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0.0" iyy="0.03" iyz="-0.002" izz="0.01"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.25 0.0 0.01"/>
      <mass value="2.0"/>
      <inertia ixx="0.004" ixy="0.0" ixz="0.001" iyy="0.02" iyz="0.0" izz="0.021"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.1 -0.03 0.02"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0.0" iyy="0.002" iyz="0.0" izz="0.0025"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0.01 -0.02 0.2" rpy="0.3 -0.2 0.9"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0.05 0.3" rpy="-0.4 1.5707963267948966 0.25"/>
    <axis xyz="0.6 0 0.8"/>
    <limit effort="60" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4 0 0" rpy="2.5 -0.6 -2.8"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" lower="-3" upper="3" velocity="2"/>
  </joint>
</robot>
