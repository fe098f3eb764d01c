# Example ros2_control controller configuration: a joint_trajectory_controller that takes the
# inverse_dynamics node's trajectories with efforts as feed-forward. This is a
# controller_manager file, not a robot parameter file.
#
# With the command interfaces position and effort, the controller forwards each point's
# positions to the position interface and its efforts to the effort interface (effort
# feed-forward trajectories, ros2_controllers #1200). The node fills the efforts in: remap its
# output to the controller's topic, and publish the planned trajectory on joint_trajectory:
#
#   ros2 run controller_manager spawner joint_state_broadcaster joint_trajectory_controller
#   ros2 run inverse_dynamics inverse_dynamics_node --ros-args \
#     --params-file src/inverse_dynamics/config/seed_robot.yaml \
#     -r joint_trajectory_with_effort:=/joint_trajectory_controller/joint_trajectory
#
# The trajectory's joint names are matched by name; here the seed robot's.
controller_manager:
  ros__parameters:
    update_rate: 1000  # [Hz]

    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster

    joint_trajectory_controller:
      type: joint_trajectory_controller/JointTrajectoryController

joint_trajectory_controller:
  ros__parameters:
    joints: [joint1, joint2, joint3, joint4, joint5, joint6]
    command_interfaces: [position, effort]
    state_interfaces: [position, velocity]
