<?xml version="1.0"?>
<!-- The planar two-link arm of planar_2r.yaml as a URDF (the closed form is in that file's
     header): two revolute joints about z, uniform rods along x. URDF has no gravity: give
     urdf_to_params the gravity option 0,-9.81,0 (the arm moves in the x-y plane, gravity along
     -y). Units: m, rad, kg, kg m^2, N m. -->
<robot name="planar_2r">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit effort="60" lower="-3.14" upper="3.14" velocity="3"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.16666666666666666" iyz="0"
               izz="0.16666666666666666"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="1.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="30" lower="-3.14" upper="3.14" velocity="3"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.4 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/>
    </inertial>
  </link>
</robot>
