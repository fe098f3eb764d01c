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

"""The node's console script before ROS starts: its help, misplaced arguments, no ROS installed."""

import subprocess
import sys

from inverse_dynamics.node.options import NODE_OPTIONS, TOPICS
import pytest
from test_imports import BLOCKED


def test_the_node_without_ros_says_what_to_install():
    code = BLOCKED + 'from inverse_dynamics.tools.cli import node_main\nsys.exit(node_main([]))\n'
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


def _node_main(*arguments):
    code = (BLOCKED + 'from inverse_dynamics.tools.cli import node_main\n'
            f'sys.exit(node_main(["inverse_dynamics_node", *{list(arguments)!r}]))\n')
    return subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120)


@pytest.mark.parametrize('option', ['--help', '-h'])
def test_help_lists_every_topic_and_parameter_without_ros(option):
    result = _node_main(option, '--ros-args', '-p', 'enabled:=false')
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith('usage: inverse_dynamics_node [-h] [--precompile] '
                                    '[--ros-args ')
    words = result.stdout.split()
    for topic in TOPICS:
        assert topic.name in words and topic.message_type in words, topic.name
    for option in NODE_OPTIONS:
        assert option.name in words, option.name


def test_arguments_before_ros_args_are_refused_with_where_they_go():
    # rclpy would ignore them: the node would start with the default robot.
    result = _node_main('--params-file', 'robot.yaml')
    assert result.returncode == 2
    assert result.stderr == (
        'inverse_dynamics_node: error: unrecognized arguments: --params-file robot.yaml (ROS '
        'arguments go after --ros-args: inverse_dynamics_node --ros-args --params-file FILE '
        '-p NAME:=VALUE; see inverse_dynamics_node --help)\n')
