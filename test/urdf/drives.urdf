<?xml version="1.0"?>
<!-- Two joints with friction (<dynamics>), a Drake rotor inertia and gear ratio on the
     shoulder's transmission, and a tool0 frame folded into the last link. -->
<robot name="drives" xmlns:drake="http://drake.mit.edu">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-3" upper="3" velocity="2"/>
    <dynamics damping="0.8" friction="1.5"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="40" lower="-3" upper="3" velocity="2"/>
    <dynamics damping="0.3"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.015"/>
    </inertial>
  </link>
  <joint name="flange" type="fixed">
    <parent link="fore"/>
    <child link="tool0"/>
    <origin xyz="0.4 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="tool0"/>
  <transmission name="shoulder_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="shoulder_motor">
      <mechanicalReduction>100</mechanicalReduction>
      <drake:rotor_inertia value="0.00002"/>
      <drake:gear_ratio value="100"/>
    </actuator>
  </transmission>
  <transmission name="elbow_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="elbow">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="elbow_motor">
      <mechanicalReduction>50</mechanicalReduction>
    </actuator>
  </transmission>
</robot>
