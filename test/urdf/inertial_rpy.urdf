<?xml version="1.0"?>
<!-- Two revolute joints; each link's inertial frame is offset and rotated (rpy), and the
     tensors have products of inertia, so a tensor left unrotated changes M, C and g. -->
<robot name="inertial_rpy">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0.05 -0.02 0.3" rpy="0.4 -0.7 1.1"/>
      <mass value="2.5"/>
      <inertia ixx="0.04" ixy="0.003" ixz="-0.002" iyy="0.05" iyz="0.001" izz="0.02"/>
    </inertial>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0.2 0.01 -0.03" rpy="-1.2 0.3 -0.5"/>
      <mass value="1.2"/>
      <inertia ixx="0.002" ixy="-0.0004" ixz="0.0003" iyy="0.01" iyz="0.0002" izz="0.011"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 0 0.45"/>
    <axis xyz="1 0 0"/>
    <limit effort="40" lower="-3" upper="3" velocity="2"/>
  </joint>
</robot>
