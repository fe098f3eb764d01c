<?xml version="1.0"?>
<!-- Massless links in the chain: link2 has no inertial, link3 an explicit zero one; each is
     the whole body of its joint, so the model must hold mass 0 with a zero inertia. -->
<robot name="massless">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.2"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.0" ixz="0.001" iyy="0.02" iyz="0.0" izz="0.004"/>
    </inertial>
  </link>
  <link name="link2"/>
  <link name="link3">
    <inertial>
      <origin xyz="0.1 0.2 0.3"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.12 0.0 0.0" rpy="0.5 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.0004" ixy="0.0" ixz="0.0" iyy="0.002" iyz="0.0001" izz="0.002"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit effort="40" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/>
    <limit effort="40" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.05" rpy="0 0 0.3"/>
    <axis xyz="1 0 0"/>
    <limit effort="40" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="40" lower="-3" upper="3" velocity="2"/>
  </joint>
</robot>
