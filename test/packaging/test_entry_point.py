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

"""The node's console script without ROS installed: one line that says what to install."""

import subprocess
import sys

from test_imports import BLOCKED


def test_the_node_without_ros_says_what_to_install():
    code = BLOCKED + 'from inverse_dynamics.cli import node_main\nsys.exit(node_main([]))\n'
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 1
    assert result.stdout == ''
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith('inverse_dynamics_node: error: ROS 2 is not available (')
    assert lines[0].endswith(
        'source a ROS 2 Jazzy installation (source /opt/ros/jazzy/setup.bash), or pip install '
        'ros-jazzy-rclpy ros-jazzy-common-interfaces ros-jazzy-rmw-fastrtps-cpp')
