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
read ``-0.5,0.2`` as an option. :func:`node_main` is the ``inverse_dynamics_node`` entry point
(:func:`simulate_arm_main` that of ``simulate_arm``): it imports the node only when run, so
that a missing ROS installation gets a message that says what to install. Never imports ROS
itself.
"""

import argparse
import re
import sys
import textwrap
import time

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


def wrapped(text: str, indent: str) -> str:
    """Return ``text`` filled to 94 columns, every line indented by ``indent`` (help texts)."""
    return textwrap.fill(text, 94, initial_indent=indent, subsequent_indent=indent)


def node_help() -> str:
    """Return the text of ``inverse_dynamics_node --help``: usage, topics, parameters."""
    from inverse_dynamics.node.options import NODE_OPTIONS, TOPICS

    lines = [
        'usage: inverse_dynamics_node [-h] [--precompile] [--ros-args [--params-file FILE] '
        '[-p NAME:=VALUE] [-r FROM:=TO] ...]',
        '',
        wrapped('Publish the joint efforts tau = M(q) qdd + C(q, qd) qd + g(q) + tau_f of every '
                'joint_states message.', ''),
        '',
        wrapped('--precompile: compile every numba kernel of the package into its disk cache '
                '(with progress; about a minute on two cores, once after an install or an '
                'update; a later run finds them cached and returns at once), then exit. '
                'Without it, the first start after an install compiles what the node needs '
                'first, some 10 s, and says so.', ''),
        '',
        wrapped('The robot and these parameters come from a parameter file (--params-file '
                'FILE, e.g. config/seed_robot.yaml; without one the shipped seed robot is '
                'used, and the node says so) or from -p NAME:=VALUE; with '
                'model_source:=robot_description, from a URDF on the robot_description topic.',
                ''),
        '',
        'topics:']
    for topic in TOPICS:
        role = 'in ' if topic.subscribed else 'out'
        lines.append(f'  {role} {topic.name:<29} {topic.message_type}')
        lines.append(wrapped(topic.description, ' ' * 36))
    lines += ['', 'parameters (besides the robot: joints, gravity, one map per joint):']
    for option in NODE_OPTIONS:
        default = repr(option.default) if isinstance(option.default, str) else option.default
        lines.append(f'  {option.name:<24} default {default}')
        lines.append(wrapped(option.description, ' ' * 6))
    lines += ['', 'examples:',
              '  inverse_dynamics_node --precompile',
              '  inverse_dynamics_node --ros-args --params-file config/seed_robot.yaml',
              '  ros2 run inverse_dynamics inverse_dynamics_node --ros-args -p '
              'velocity_source:=differentiate -r joint_states:=/arm/joint_states']
    return '\n'.join(lines) + '\n'


def _ros_program(program: str, help_text, load_main, args) -> int:
    """Check the program's own arguments, then run ``load_main()(args)``; say what is missing."""
    arguments = list(sys.argv if args is None else args)[1:]
    own = arguments[:arguments.index('--ros-args')] if '--ros-args' in arguments else arguments
    if '-h' in own or '--help' in own:
        sys.stdout.write(help_text())
        return 0
    if own:
        print(f'{program}: error: unrecognized arguments: {" ".join(own)} (ROS '
              f'arguments go after --ros-args: {program} --ros-args --params-file '
              f'FILE -p NAME:=VALUE; see {program} --help)', file=sys.stderr)
        return 2
    try:
        main = load_main()
    except ImportError as error:  # rclpy, a message package or the middleware library
        return fail(program, (
            f'ROS 2 is not available ({error}): source a ROS 2 Jazzy installation '
            f'(source /opt/ros/jazzy/setup.bash), or pip install {ROS_PACKAGES}'))
    return main(args)


def precompile_main(program: str) -> int:
    """
    Compile every numba kernel of the package into its disk cache, with progress on stdout.

    :param program: the name that prefixes the lines.
    :return: the exit code, 0.
    """
    from inverse_dynamics.mathematics.compilation import precompile

    started = time.monotonic()
    compiled = precompile(lambda line: print(f'{program}: {line}', flush=True))
    if compiled:
        print(f'{program}: numba kernels compiled and cached in {time.monotonic() - started:.0f}'
              ' s; the node and the tools start without compiling now', flush=True)
    else:
        print(f'{program}: every numba kernel is cached already (nothing to compile)',
              flush=True)
    return 0


def node_main(args=None) -> int:
    """
    Run ``inverse_dynamics_node``, or say in one line what to install if ROS is missing.

    Arguments before ``--ros-args`` are the program's own: ``-h``/``--help`` prints
    :func:`node_help`; ``--precompile`` compiles every numba kernel of the package into the
    disk cache and exits (no ROS needed); any other is an error that says where ROS arguments
    go (rclpy would ignore it, and a ``--params-file`` in the wrong place would leave the
    default robot).

    :param args: command-line arguments (default: ``sys.argv``).
    :return: the exit code.
    """
    arguments = list(sys.argv if args is None else args)[1:]
    own = arguments[:arguments.index('--ros-args')] if '--ros-args' in arguments else arguments
    if own == ['--precompile']:
        return precompile_main('inverse_dynamics_node')

    def load():
        from inverse_dynamics.node.inverse_dynamics_node import main
        return main

    return _ros_program('inverse_dynamics_node', node_help, load, args)


def simulate_arm_help() -> str:
    """Return the text of ``simulate_arm --help``: usage, topics, parameters."""
    from inverse_dynamics.node.arm_step import SIMULATION_PARAMETERS, SIMULATION_TOPICS

    lines = [
        'usage: simulate_arm [-h] [--ros-args [--params-file FILE] [-p NAME:=VALUE] '
        '[-r FROM:=TO] ...]',
        '',
        wrapped('Simulate the arm of a robot file with MuJoCo in real time: effort commands in, '
                'joint states out.', ''),
        '',
        wrapped('The robot comes from the parameters the inverse_dynamics node reads (a '
                'parameter file, the shipped seed robot without one, or a URDF on '
                'robot_description with model_source:=robot_description). Needs mujoco.', ''),
        '',
        'topics:']
    for topic in SIMULATION_TOPICS:
        role = 'in ' if topic.subscribed else 'out'
        lines.append(f'  {role} {topic.name:<29} {topic.message_type}')
        lines.append(wrapped(topic.description, ' ' * 36))
    lines += ['', 'parameters (besides the robot; all fixed at start-up):']
    for option in SIMULATION_PARAMETERS:
        default = repr(option.default) if isinstance(option.default, str) else option.default
        lines.append(f'  {option.name:<24} default {default}')
        lines.append(wrapped(option.description, ' ' * 6))
    lines += ['', 'example:',
              '  ros2 run inverse_dynamics simulate_arm --ros-args --params-file '
              'config/seed_robot.yaml -p initial_positions:=[0.3,-0.5,0.1,0.4,-0.2,0.7]']
    return '\n'.join(lines) + '\n'


def simulate_arm_main(args=None) -> int:
    """
    Run ``simulate_arm``, or say in one line what to install if ROS is missing.

    :param args: command-line arguments (default: ``sys.argv``).
    :return: the exit code.
    """
    def load():
        from inverse_dynamics.node.simulate_arm_node import main
        return main

    return _ros_program('simulate_arm', simulate_arm_help, load, args)
