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
What the command-line programs share: one-line errors, negative number lists, the node launcher.

Every program prints an error as ``<program>: error: <message>`` on one line and exits 1
(argparse's usage errors exit 2), never with a traceback. Values such as ``--position
-0.5,0.2`` are joined into ``--position=-0.5,0.2`` before argparse, which would otherwise
read ``-0.5,0.2`` as an option. :func:`node_main` is the ``inverse_dynamics_node`` entry point:
it imports the node only when run, so that a missing ROS installation gets a message that
says what to install. Never imports ROS itself.
"""

import argparse
import re
import sys

# A value that starts like a negative number: -0.5, -.5, -1e-3, -0,0,0
_NEGATIVE = re.compile(r'-(\d|\.\d)')
ROS_PACKAGES = ('ros-jazzy-rclpy ros-jazzy-common-interfaces ros-jazzy-rmw-fastrtps-cpp')


def join_negative_values(arguments, options):
    """
    Return ``arguments`` with ``--option -0.5,...`` joined into ``--option=-0.5,...``.

    :param arguments: the command line without the program name.
    :param options: the options whose values may start with a minus sign.
    :return: a new list.
    """
    joined, rest = [], list(arguments)
    while rest:
        argument = rest.pop(0)
        if argument in options and rest and _NEGATIVE.match(rest[0]):
            argument = f'{argument}={rest.pop(0)}'
        joined.append(argument)
    return joined


class ArgumentParser(argparse.ArgumentParser):
    """argparse, with a hint where a value option got no value."""

    def __init__(self, *args, value_options=(), **kwargs):
        """
        Make the parser.

        :param value_options: options that take a (possibly negative) number list.
        """
        super().__init__(*args, **kwargs)
        self.value_options = tuple(value_options)

    def error(self, message):
        """Print the usage and the message (with what to write instead) and exit 2."""
        if 'expected one argument' in message and any(
                option in message for option in self.value_options):
            message += (' (give a value list after it, and write negative values with "=": '
                        f'{self.value_options[0]}=-0.5,0.2)')
        super().error(message)


def fail(program: str, error) -> int:
    """Print ``error`` as the program's one-line error on stderr; return the exit code 1."""
    print(f'{program}: error: {error}', file=sys.stderr)
    return 1


def node_main(args=None) -> int:
    """
    Run ``inverse_dynamics_node``, or say in one line what to install if ROS is missing.

    :param args: command-line arguments (default: ``sys.argv``).
    :return: the exit code.
    """
    try:
        from inverse_dynamics.node import main
    except ImportError as error:  # rclpy, a message package or the middleware library
        return fail('inverse_dynamics_node', (
            f'ROS 2 is not available ({error}): source a ROS 2 Jazzy installation '
            f'(source /opt/ros/jazzy/setup.bash), or pip install {ROS_PACKAGES}'))
    return main(args)
