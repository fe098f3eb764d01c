# Copyright 2026 The inverse_dynamics Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Null relay: the inverse_dynamics node's topics and QoS with no dynamics and no validation.

The floor that the end-to-end benchmark compares the real node against: it subscribes
``joint_states`` and, per message, publishes ``joint_torques`` (sensor_msgs/JointState: the
input's header, names, positions and velocities, effort = 0) and ``effort_commands``
(std_msgs/Float64MultiArray of zeros), with the node's own QoS profiles (imported from it).
Whatever the node costs beyond this relay is the price of its own work.

Run: ``python benchmarks/null_relay.py [--executor single|events|events_once]`` (set
``ROS_AUTOMATIC_DISCOVERY_RANGE`` and ``ROS_DOMAIN_ID`` first).
"""

import sys

from inverse_dynamics.node.inverse_dynamics_node import INPUT_QOS, OUTPUT_QOS
from rclpy.node import Node
from sensor_msgs.msg import JointState
from spinning import run_process
from std_msgs.msg import Float64MultiArray


class NullRelay(Node):
    """Answer every JointState with zero efforts on the node's two output topics."""

    def __init__(self, **kwargs):
        super().__init__('null_relay', **kwargs)
        self._torques = self.create_publisher(JointState, 'joint_torques', OUTPUT_QOS)
        self._commands = self.create_publisher(Float64MultiArray, 'effort_commands', OUTPUT_QOS)
        self.create_subscription(JointState, 'joint_states', self._relay, INPUT_QOS)

    def _relay(self, message):
        zeros = [0.0] * len(message.name)
        torques = JointState()
        torques.header = message.header
        torques.name = message.name
        torques.position = message.position
        torques.velocity = message.velocity
        torques.effort = zeros
        self._torques.publish(torques)
        self._commands.publish(Float64MultiArray(data=zeros))


def main(args=None):
    """
    Run the relay until SIGINT or SIGTERM.

    :param args: command-line arguments, ROS arguments included (default: ``sys.argv``).
    :return: the process exit code.
    """
    return run_process(__doc__.strip().splitlines()[0], lambda arguments: NullRelay(), args)


if __name__ == '__main__':
    sys.exit(main())
