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
The node's own parameters (modes and switches), declared here so that ROS-free code knows them.

The robot model parameters (``joints``, ``gravity``, one map per joint) live in
:mod:`inverse_dynamics.mathematics.model`; this module lists the node's behaviour parameters, which
    may share
the same parameter file. The node declares exactly these, with these types, defaults and
descriptions, and :mod:`inverse_dynamics.robot_files.params_file` tells them apart from the
model's, so that the node and the tools read one file the same way.
"""

from dataclasses import dataclass
from typing import Any, Optional, Tuple

from inverse_dynamics.mathematics.model import check_number


@dataclass(frozen=True)
class NodeOption:
    """One node parameter: its name, typed default, description and allowed values."""

    name: str
    default: Any
    description: str
    choices: Tuple[str, ...] = ()
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    # 0 means "off"; any other value must be at least this (a timer period, say)
    smallest_nonzero: Optional[float] = None
    read_only: bool = False

    @property
    def constraints(self) -> str:
        """Return the allowed values in words, for the parameter's descriptor."""
        constraints = []
        if self.choices:
            constraints.append(f'one of: {", ".join(self.choices)}')
        if self.minimum is not None:
            constraints.append(f'>= {self.minimum}')
        if self.maximum is not None:
            constraints.append(f'<= {self.maximum}')
        if self.smallest_nonzero is not None:
            constraints.append(f'0 (off) or >= {self.smallest_nonzero}')
        return '; '.join(constraints)

    def check(self, value):
        """
        Return ``value`` converted to the option's type, or raise ``ValueError`` naming it.

        :param value: the value to check (a ROS parameter value or a YAML scalar).
        :return: the value as ``bool``, ``float`` or ``str``, like the default.
        """
        kind = type(self.default)
        if kind is bool:
            if not isinstance(value, bool):
                raise ValueError(f'{self.name}: must be a bool, got {value!r}')
            return value
        if kind is float:
            value = check_number(value, self.name, minimum=self.minimum, limit=None)
            if self.maximum is not None and value > self.maximum:
                raise ValueError(f'{self.name}: must be <= {self.maximum}, got {value!r}')
            if self.smallest_nonzero is not None and 0.0 < value < self.smallest_nonzero:
                raise ValueError(f'{self.name}: must be 0 (off) or >= {self.smallest_nonzero}, '
                                 f'got {value!r}')
            return value
        if not isinstance(value, str):
            raise ValueError(f'{self.name}: must be a string, got {value!r}')
        if self.choices and value not in self.choices:
            raise ValueError(
                f'{self.name}: must be one of {", ".join(self.choices)}, got {value!r}')
        return value


NODE_OPTIONS = (
    NodeOption(
        'model_source', 'parameters',
        'Where the robot model comes from: "parameters" (joints, gravity and one map per joint '
        'in this node\'s parameters) or "robot_description" (a URDF received on the '
        'robot_description topic, converted between base_link and tip_link). Read-only: fixed '
        'at start-up.',
        choices=('parameters', 'robot_description'), read_only=True),
    NodeOption(
        'base_link', '',
        'robot_description mode: first link of the chain (empty: the URDF root).'),
    NodeOption(
        'tip_link', '',
        'robot_description mode: last link of the chain (empty: the single leaf).'),
    NodeOption(
        'velocity_source', 'message',
        'Joint velocities: "message" (JointState.velocity; a message without it is dropped), '
        '"differentiate" (finite difference of successive positions) or "zero".',
        choices=('message', 'differentiate', 'zero')),
    NodeOption(
        'acceleration_source', 'differentiate',
        'Joint accelerations: "differentiate" (finite difference of successive velocities over '
        'the header stamps, zero until two velocities exist) or "zero" (tau = C qd + g).',
        choices=('differentiate', 'zero')),
    NodeOption(
        'acceleration_filter_hz', 0.0,
        'Cut-off frequency [Hz] of a first-order low-pass on differentiated velocities and '
        'accelerations; 0 disables the filter.',
        minimum=0.0),
    NodeOption(
        'max_stamp_gap', 0.0,
        'Largest header stamp step [s] across which differentiation continues; a larger gap, '
        'a repeated or a backwards stamp restarts it. 0 (default): automatic, 5 times the '
        'median step of the last 32 inputs, so any input rate works; a large value such as '
        '1e9: never restart on a gap.',
        minimum=0.0),
    NodeOption(
        'include_inertia', True, 'Add the inertial term M(q) qdd to the published efforts.'),
    NodeOption(
        'command_measured_acceleration', False,
        'Add M(q) qdd with the measured (differentiated) qdd to effort_commands too. Off by '
        'default, so effort_commands are C qd + g + friction: a command with the measured '
        "acceleration's M qdd is positive feedback that cancels the arm's inertia, and the loop "
        'diverges with a PD around it or a plant lighter than the model (doc/physics.md). '
        'joint_torques include M qdd either way.'),
    NodeOption(
        'include_coriolis', True,
        'Add the Coriolis and centrifugal term C(q, qd) qd to the published efforts.'),
    NodeOption(
        'include_gravity', True, 'Add the gravity term g(q) to the published efforts.'),
    NodeOption(
        'include_friction', True,
        "Add the drives' friction viscous qd + coulomb tanh(qd / smoothing_velocity) to the "
        'published efforts.'),
    NodeOption(
        'include_wrench', True,
        'Add J^T w of the commanded tip wrench w (topic tip_wrench) to the published efforts.'),
    NodeOption(
        'wrench_timeout', 0.5,
        'A tip wrench not renewed within this time [s] stops counting (0: it never expires).',
        minimum=0.0),
    NodeOption(
        'enabled', True,
        'Publish efforts (false: publish none, on either path, until it is true again).'),
    NodeOption(
        'input_timeout', 0.0,
        'When no joint_states message has been accepted for this long [s], /diagnostics '
        'reports ERROR (stale input) and timeout_action applies (0: off).',
        minimum=0.0, smallest_nonzero=0.01),
    NodeOption(
        'timeout_action', 'none',
        'What a stale input, and a shutdown by SIGINT or SIGTERM, do to the outputs: "none" '
        '(the last command stands) or "zero" (publish one zero effort command).',
        choices=('none', 'zero')),
    NodeOption(
        'external_torques', False,
        'Estimate the efforts the environment exerts on the arm (a momentum observer on '
        'JointState.effort, which must be what the joints exert) and publish them on '
        'external_torques, with external_wrench and collision.'),
    NodeOption(
        'observer_gain', 50.0,
        'Gain K [1/s] of the momentum observer: external_torques follow the external efforts '
        'with the time constant 1 / K (larger: faster and noisier).',
        minimum=0.1),
    NodeOption(
        'collision_hold', 0.1,
        'A collision (the collision topic true) lasts until every joint has been within its '
        'collision_threshold for this long [s].',
        minimum=0.0),
    NodeOption(
        'wrench_frame', '',
        'Frame of external_wrench, the wrench that explains external_torques: a frame fixed '
        "to a link (a joint's, or in robot_description mode a URDF link such as tool0; empty: "
        "the last joint's), at its origin and in its axes."),
    NodeOption(
        'diagnostics_period', 1.0,
        'Period [s] of the DiagnosticArray published on /diagnostics, 0.01 to 3600; 0 '
        'disables it.',
        minimum=0.0, maximum=3600.0, smallest_nonzero=0.01),
)

NODE_OPTION_NAMES = frozenset(option.name for option in NODE_OPTIONS)


@dataclass(frozen=True)
class Topic:
    """One topic of the node: its name (relative unless it starts with /), type and role."""

    name: str
    message_type: str
    subscribed: bool
    description: str


TOPICS = (
    Topic('joint_states', 'sensor_msgs/JointState', True,
          'joint positions (and velocities) by name, in any order'),
    Topic('joint_trajectory', 'trajectory_msgs/JointTrajectory', True,
          'planned trajectories whose efforts are to be filled in'),
    Topic('tip_wrench', 'geometry_msgs/WrenchStamped', True,
          'a wrench to exert at the tip: J^T w is added (include_wrench)'),
    Topic('payload', 'geometry_msgs/InertiaStamped', True,
          'the payload held at the tip (latched; m = 0 removes it)'),
    Topic('robot_description', 'std_msgs/String', True,
          'the URDF, with model_source robot_description only'),
    Topic('joint_torques', 'sensor_msgs/JointState', False,
          'the efforts by joint name, with the input header'),
    Topic('effort_commands', 'std_msgs/Float64MultiArray', False,
          'the efforts in model joint order (forward_command_controller)'),
    Topic('joint_trajectory_with_effort', 'trajectory_msgs/JointTrajectory', False,
          "each joint_trajectory with its points' efforts filled in"),
    Topic('external_torques', 'sensor_msgs/JointState', False,
          'the estimated external efforts by joint name (effort), with the input header '
          '(external_torques)'),
    Topic('external_wrench', 'geometry_msgs/WrenchStamped', False,
          'the wrench at wrench_frame that explains them (external_torques)'),
    Topic('collision', 'std_msgs/Bool', False,
          'true while an external effort is beyond its collision_threshold (latched)'),
    Topic('/diagnostics', 'diagnostic_msgs/DiagnosticArray', False,
          'counters, rates and the input state (diagnostics_period)'),
)
