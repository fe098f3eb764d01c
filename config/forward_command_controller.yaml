# Example ros2_control controller configuration: a forward_command_controller that writes the
# inverse_dynamics node's efforts [N m for revolute, N for prismatic joints] to the joints'
# effort command interfaces. This is a controller_manager file, not a robot parameter file.
#
# The controller takes std_msgs/Float64MultiArray on /<controller>/commands; the node publishes
# exactly that on effort_commands, so remap it (from the workspace root):
#
#   ros2 run controller_manager spawner joint_state_broadcaster effort_controller
#   ros2 run inverse_dynamics inverse_dynamics_node --ros-args \
#     --params-file src/inverse_dynamics/config/seed_robot.yaml \
#     -r effort_commands:=/effort_controller/commands
#
# The joint_state_broadcaster publishes the /joint_states that the node reads.
#
# Float64MultiArray carries no joint names: `joints` below must list the model's joints in the
# model's order (the node's `joints` parameter, here the seed robot's).
controller_manager:
  ros__parameters:
    update_rate: 1000  # [Hz]

    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster

    effort_controller:
      type: forward_command_controller/ForwardCommandController

effort_controller:
  ros__parameters:
    joints: [joint1, joint2, joint3, joint4, joint5, joint6]
    interface_name: effort
