<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>inverse_dynamics</name>
  <version>0.1.0</version>
  <description>
    Inverse dynamics of a serial arm (tau = M(q) qdd + C(q, qd) qd + g(q)) from
    sensor_msgs/JointState, published as effort commands; robot from YAML link parameters or URDF.
  </description>
  <maintainer email="maintainers@inverse-dynamics.invalid">inverse_dynamics maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- for the offline tools only: torque_profile, identify_dynamics, the symbolic derivation -->
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-sympy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- for the simulated arm (simulate_arm, the physics tests) only: MuJoCo, which rosdistro
       knows as a pip key (python3-mujoco-pip, Debian and Ubuntu), with no system package -->
  <exec_depend>python3-mujoco-pip</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>pinocchio</test_depend>
  <test_depend>example-robot-data</test_depend>
  <test_depend>python3-colcon-common-extensions</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
