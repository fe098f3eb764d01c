<?xml version="1.0"?>
<!-- A rail carrying a two-joint arm with a gripper. Below the hand, three movable joints
     branch (two fingers, the right one a mimic joint with an offset, and a camera tilt), so
     the tip must be chosen; with the tip at the hand they are locked and lumped into it.
     With the base at arm_base, the rail lies outside the chain. -->
<robot name="gripper">
  <link name="world"/>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="3.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>
    </inertial>
  </link>
  <link name="arm_base"/>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.0 0.01 0.2" rpy="0.1 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.03" ixy="0.0" ixz="0.001" iyy="0.03" iyz="0.0" izz="0.004"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0.0 0.0 0.06"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.0012" iyz="0.0" izz="0.0009"/>
    </inertial>
  </link>
  <link name="left_finger">
    <inertial>
      <origin xyz="0.0 0.01 0.03"/>
      <mass value="0.05"/>
      <inertia ixx="0.00002" ixy="0.0" ixz="0.0" iyy="0.00002" iyz="0.0" izz="0.00001"/>
    </inertial>
  </link>
  <link name="right_finger">
    <inertial>
      <origin xyz="0.0 -0.01 0.03" rpy="0 0 3.141592653589793"/>
      <mass value="0.05"/>
      <inertia ixx="0.00002" ixy="0.000003" ixz="0.0" iyy="0.00003" iyz="0.0" izz="0.00001"/>
    </inertial>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0.03 0.0 0.01"/>
      <mass value="0.15"/>
      <inertia ixx="0.0001" ixy="0.0" ixz="0.0" iyy="0.0002" iyz="0.0" izz="0.0002"/>
    </inertial>
  </link>
  <link name="tcp"/>
  <joint name="rail" type="prismatic">
    <parent link="world"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.1" rpy="0.2 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="800" lower="0" upper="2" velocity="1"/>
  </joint>
  <joint name="carriage_to_arm" type="fixed">
    <parent link="carriage"/>
    <child link="arm_base"/>
    <origin xyz="0 0 0.1" rpy="0 0.3 1.0"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="arm_base"/>
    <child link="upper_arm"/>
    <axis xyz="0 1 0"/>
    <limit effort="120" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="upper_arm"/>
    <child link="hand"/>
    <origin xyz="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="hand"/>
    <child link="left_finger"/>
    <origin xyz="0 0.02 0.1"/>
    <axis xyz="0 1 0"/>
    <limit effort="50" lower="0" upper="0.04" velocity="0.1"/>
  </joint>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="hand"/>
    <child link="right_finger"/>
    <origin xyz="0 -0.02 0.1"/>
    <axis xyz="0 -1 0"/>
    <limit effort="50" lower="0" upper="0.04" velocity="0.1"/>
    <mimic joint="left_finger_joint" multiplier="1.0" offset="0.01"/>
  </joint>
  <joint name="camera_tilt" type="revolute">
    <parent link="hand"/>
    <child link="camera"/>
    <origin xyz="0.05 0 0.02"/>
    <axis xyz="0 1 0"/>
    <limit effort="1" lower="-1" upper="1" velocity="1"/>
  </joint>
  <joint name="hand_to_tcp" type="fixed">
    <parent link="hand"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.15"/>
  </joint>
</robot>
