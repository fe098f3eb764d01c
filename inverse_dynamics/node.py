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
The inverse_dynamics ROS 2 node: sensor_msgs/JointState in, joint efforts out.

Thin wiring: ROS parameters -> :class:`~inverse_dynamics.model.RobotModel` (the core validates)
-> one subscription and two publishers. For every accepted ``joint_states`` message (event
driven, no timer) it computes tau = M(q) qdd + C(q, qd) qd + g(q) with the recursive
Newton-Euler algorithm of :mod:`inverse_dynamics.dynamics` and publishes it on
``joint_torques`` (sensor_msgs/JointState, the input's header) and ``effort_commands``
(std_msgs/Float64MultiArray, model joint order). Units: rad, m, s, N m, N.

Joint states are read by name. Velocities qd come from the message, from backward differences
of positions, or are zero; accelerations qdd from backward differences of velocities over the
header stamps, optionally smoothed by a first-order low-pass, or are zero. The term switches
zero qdd (include_inertia) or qd (include_coriolis) in the RNEA call, or drop gravity.

This is the only module of the package that imports rclpy and message packages.
"""

import array
from dataclasses import dataclass
import math
from pathlib import Path
import signal
import sys
import threading
import time
from typing import Any, Dict, Mapping, Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from inverse_dynamics.dynamics import gather_finite, saturated_inverse_dynamics
from inverse_dynamics.model import (
    ConfigError,
    DEFAULT_GRAVITY,
    load_parameters_file,
    model_from_parameters,
    model_parameter_names,
    model_warnings,
    NODE_NAME,
    RobotModel,
)
from inverse_dynamics.options import NODE_OPTIONS
from inverse_dynamics.urdf import model_from_urdf
import numpy as np
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
import rclpy
from rclpy.exceptions import (
    InvalidParameterException,
    InvalidParameterTypeException,
    InvalidParameterValueException,
)
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String

PACKAGE_NAME = 'inverse_dynamics'
DEFAULT_PARAMETERS_FILE = 'seed_robot.yaml'
# Drop reasons, in the order the diagnostics list them.
DROP_REASONS = (
    'no_model',           # robot_description mode, no valid description received yet
    'missing_joint',      # a model joint is not in JointState.name
    'duplicate_names',    # JointState.name lists a joint twice
    'length_mismatch',    # position (or a non-empty velocity / effort) differs in length from name
    'missing_velocity',   # velocity_source message, but JointState.velocity is empty
    'non_finite',         # NaN or infinity in a used position or velocity
    'non_finite_effort',  # the efforts overflowed (absurd but finite input)
    'internal_error',     # a bug: logged with its exception, the node keeps running
)
RESET_REASONS = ('backwards', 'repeated', 'gap')
WARNING_PERIOD = 5.0  # [s] throttle of the per-message warnings
_INDEX_CACHE_SIZE = 64  # distinct JointState.name tuples remembered per model
# Best effort, so reliable and best-effort publishers both connect (the sensor-data profile),
# but 100 deep: at 1 kHz a 100 ms stall of this process loses nothing (depth 5 lost 0.5% in the
# benchmark, as much as a node doing no work at all). Both are overridable at start-up with the
# qos_overrides.<topic>.<publisher|subscription>.<policy> parameters.
INPUT_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT,
                       durability=DurabilityPolicy.VOLATILE)
OUTPUT_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
_SPIN_TIMEOUT = 0.1  # [s] longest wait of the executor loop before it checks for shutdown
_RCLError = rclpy_implementation.RCLError

_MODEL_DESCRIPTIONS = {
    'joints': 'Ordered joint names of the serial chain, base to tip (the order of every output).',
    'gravity': 'Gravity vector [m/s^2] in the base frame.',
    'type': 'Joint type: revolute or prismatic.',
    'axis': 'Joint axis (unit vector, normalized on load) in the joint frame.',
    'origin_xyz': 'Joint origin [m] in the previous joint frame (the base for the first joint).',
    'origin_rpy': 'Joint origin roll, pitch, yaw [rad] (fixed axes) in the previous joint frame.',
    'mass': 'Mass [kg] of the link this joint moves.',
    'com': 'Centre of mass [m] of the link, in the joint frame.',
    'effort_limit': 'Effort limit [N m | N]; published efforts are saturated to +-this value.',
    'inertia': 'Inertia tensor element [kg m^2] about the centre of mass, in the joint frame.',
}


def default_parameters_file() -> Path:
    """
    Return the installed default robot parameter file, ``config/seed_robot.yaml``.

    Looked up in the ament index (a ROS workspace), then relative to the installed package
    (``<prefix>/lib/pythonX.Y/site-packages/inverse_dynamics`` -> ``<prefix>/share``, the colcon
    and virtual-environment layouts; ``<target>/inverse_dynamics`` -> ``<target>/share`` for
    ``pip install --target``), then in the source tree.

    :return: the path of an existing file.
    :raises ConfigError: if none of the places has it.
    """
    candidates = []
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(Path(get_package_share_directory(PACKAGE_NAME, print_warning=False)))
    except (ImportError, LookupError, OSError, ValueError):
        pass  # no ament index here (plain virtual environment): use the layouts below
    here = Path(__file__).resolve()
    if len(here.parents) > 4:
        candidates.append(here.parents[4] / 'share' / PACKAGE_NAME)
    candidates += [here.parents[1] / 'share' / PACKAGE_NAME, here.parents[1]]
    for directory in candidates:
        path = directory / 'config' / DEFAULT_PARAMETERS_FILE
        if path.is_file():
            return path
    raise ConfigError(f'no joints parameter given and the default robot file '
                      f'config/{DEFAULT_PARAMETERS_FILE} is not installed (looked in '
                      f'{", ".join(str(directory) for directory in candidates)})')


def _parameter_files(arguments):
    """Return the ``--params-file`` values among the ``--ros-args`` of a command line."""
    files, inside = [], False
    arguments = list(arguments)
    for position, argument in enumerate(arguments):
        if argument == '--ros-args':
            inside = True
        elif argument == '--':
            inside = False
        elif inside and argument == '--params-file' and position + 1 < len(arguments):
            files.append(arguments[position + 1])
    return tuple(files)


def _plain(value):
    """Return a parameter value as plain Python (lists, not array.array), as the core expects."""
    if isinstance(value, (array.array, tuple)):
        return list(value)
    return value


def _model_description(name: str) -> str:
    if name in _MODEL_DESCRIPTIONS:
        return _MODEL_DESCRIPTIONS[name]
    parts = name.split('.')
    key = parts[1] if len(parts) > 1 else name
    text = _MODEL_DESCRIPTIONS.get(key, 'Robot model parameter.')
    return f'{parts[0]}: {text}'


class _BackwardDifference:
    """dx/dt ~ (x_k - x_{k-1}) / dt, low-passed; zero until two samples exist; staged updates."""

    __slots__ = ('previous', 'value', 'samples', '_previous', '_value', '_samples')

    def __init__(self, dof: int):
        self.previous = np.zeros(dof)
        self.value = np.zeros(dof)
        self.samples = 0
        # The update of the message being processed, kept apart until it is accepted.
        self._previous = np.zeros(dof)
        self._value = np.zeros(dof)
        self._samples = None

    def restart(self) -> np.ndarray:
        self._value[:] = 0.0
        np.copyto(self._previous, self.previous)
        self._samples = 0
        return self._value

    def update(self, x: np.ndarray, dt: Optional[float], time_constant: float) -> np.ndarray:
        np.copyto(self._previous, x)
        if dt is None or self.samples == 0:
            self._value[:] = 0.0
            self._samples = 1
            return self._value
        raw = (x - self.previous) / dt
        if self.samples == 1 or time_constant == 0.0:
            # The first difference initializes the filter instead of ramping up from zero.
            np.copyto(self._value, raw)
        else:
            np.copyto(self._value, self.value + (dt / (dt + time_constant)) * (raw - self.value))
        self._samples = 2
        return self._value

    def commit(self):
        if self._samples is not None:
            self.previous, self._previous = self._previous, self.previous
            self.value, self._value = self._value, self.value
            self.samples, self._samples = self._samples, None


class Differentiator:
    """
    Joint velocities and accelerations by backward differences over the header stamps.

    v_k = (q_k - q_{k-1}) / dt_k and a_k = (v_k - v_{k-1}) / dt_k, each optionally smoothed by
    the first-order low-pass y_k = y_{k-1} + dt_k / (dt_k + T) (x_k - y_{k-1}), T = 1 / (2 pi
    f_c) (backward-Euler discretization of 1 / (1 + T s)). An estimate is zero until two of its
    inputs exist. A stamp that goes backwards, repeats, or follows the previous one by more than
    ``max_gap`` restarts both. Backward differences lag by half a sample: for a smooth
    trajectory the acceleration error is about dt / 2 |d3q/dt3|.

    Per sample: :meth:`step`, then :meth:`velocity` and/or :meth:`acceleration`, then
    :meth:`commit` once the sample is accepted; a sample that is not committed (a dropped
    message) leaves no trace.
    """

    def __init__(self, dof: int, cutoff_hz: float = 0.0, max_gap: float = 0.0):
        """
        Start empty.

        :param dof: number of joints.
        :param cutoff_hz: low-pass cut-off frequency [Hz]; 0 disables the filter.
        :param max_gap: largest stamp step [s] to differentiate across; 0 means no limit.
        """
        self._velocity = _BackwardDifference(dof)
        self._acceleration = _BackwardDifference(dof)
        self._stamp = None
        self._next_stamp = None
        self.dt = None
        self.configure(cutoff_hz, max_gap)

    def configure(self, cutoff_hz: float, max_gap: float):
        """
        Change the filter and the gap limit without restarting.

        :param cutoff_hz: low-pass cut-off frequency [Hz]; 0 disables the filter.
        :param max_gap: largest stamp step [s] to differentiate across; 0 means no limit.
        """
        self._time_constant = 1.0 / (2.0 * math.pi * cutoff_hz) if cutoff_hz > 0.0 else 0.0
        self._max_gap_ns = max_gap * 1e9 if max_gap > 0.0 else None  # float: any size

    def step(self, stamp_ns: int) -> Optional[str]:
        """
        Begin a sample at a header stamp.

        :param stamp_ns: header stamp [ns].
        :return: why differentiation restarts at this sample (``backwards``, ``repeated``,
            ``gap``), or None.
        """
        previous = self._stamp
        self._next_stamp = stamp_ns
        self.dt = None
        if previous is None:
            return None
        step = stamp_ns - previous
        if step < 0:
            return 'backwards'
        if step == 0:
            return 'repeated'
        if self._max_gap_ns is not None and step > self._max_gap_ns:
            return 'gap'
        self.dt = step * 1e-9
        return None

    def velocity(self, q: np.ndarray) -> np.ndarray:
        """
        Return the velocity estimate at this sample [rad/s | m/s] (zero at a (re)start).

        :param q: positions at this sample [rad | m].
        :return: an array owned by the differentiator, valid until the next sample.
        """
        return self._velocity.update(q, self.dt, self._time_constant)

    @property
    def velocity_ready(self) -> bool:
        """Return whether :meth:`velocity` had two positions to difference at this sample."""
        return self._velocity._samples == 2

    def acceleration(self, qd: np.ndarray, valid: bool = True) -> np.ndarray:
        """
        Return the acceleration estimate at this sample [rad/s^2 | m/s^2].

        :param qd: velocities at this sample [rad/s | m/s].
        :param valid: false when ``qd`` is not a real velocity yet (a differentiated velocity
            before two positions exist); the acceleration then restarts.
        :return: an array owned by the differentiator, valid until the next sample.
        """
        if not valid:
            return self._acceleration.restart()
        return self._acceleration.update(qd, self.dt, self._time_constant)

    def commit(self):
        """Accept the current sample: it becomes the one the next sample differences against."""
        self._stamp = self._next_stamp
        self._velocity.commit()
        self._acceleration.commit()


class _Pipeline:
    """One configuration's hot path: model, modes, name lookups and reused output messages."""

    def __init__(self, model: RobotModel, options: Mapping[str, Any]):
        dof = model.dof
        self.model = model
        self.joint_names = model.joint_names
        self.velocity_source = options['velocity_source']
        self.differentiate_acceleration = (options['acceleration_source'] == 'differentiate'
                                           and options['include_inertia']
                                           and self.velocity_source != 'zero')
        # Only differentiation needs the header stamps; otherwise they are just copied.
        self.differentiating = (self.velocity_source == 'differentiate'
                                or self.differentiate_acceleration)
        self.include_coriolis = options['include_coriolis']
        self.packed = model.packed
        self.gravity = model.gravity if options['include_gravity'] else np.zeros(3)
        self.limits = model.effort_limits
        self.clipped = np.zeros(dof, dtype=bool)
        self.zeros = np.zeros(dof)
        self.saturated = None
        self.reset = None
        self._index_cache: Dict[tuple, Any] = {}
        # The messages are published again and again; numpy views write straight into their
        # array.array fields (read back after assignment: the setters copy), so a message
        # costs no allocation of its own.
        self.torques = JointState()
        self.torques.name = list(model.joint_names)
        self.torques.position = array.array('d', bytes(8 * dof))
        self.torques.velocity = array.array('d', bytes(8 * dof))
        self.torques.effort = array.array('d', bytes(8 * dof))
        self.commands = Float64MultiArray()
        self.commands.data = array.array('d', bytes(8 * dof))
        self.q = np.frombuffer(self.torques.position, dtype=np.float64)
        self.qd = np.frombuffer(self.torques.velocity, dtype=np.float64)
        self.effort = np.frombuffer(self.torques.effort, dtype=np.float64)
        self.command = np.frombuffer(self.commands.data, dtype=np.float64)
        # Load the compiled kernels now rather than on the first message of a control loop
        # (with the argument types the messages bring: array.array buffers, intp indices).
        gather_finite(self.torques.position, np.arange(dof, dtype=np.intp), self.q)
        saturated_inverse_dynamics(self.packed, self.gravity, self.zeros, self.zeros,
                                   self.zeros, self.limits, self.effort, self.clipped)

    def _index(self, names: tuple):
        if len(self._index_cache) >= _INDEX_CACHE_SIZE:
            self._index_cache.clear()
        positions = {}
        for position, name in enumerate(names):
            positions.setdefault(name, position)
        if len(positions) != len(names):
            seen = set()
            duplicates = sorted({name for name in names if name in seen or seen.add(name)})
            result = ('duplicate_names', f'duplicate joint names: {", ".join(duplicates)}')
        else:
            missing = [name for name in self.joint_names if name not in positions]
            if missing:
                result = ('missing_joint', f'missing model joints: {", ".join(missing)}')
            else:
                result = np.array([positions[name] for name in self.joint_names], dtype=np.intp)
        self._index_cache[names] = result
        return result

    def compute(self, message: JointState, differentiator: Differentiator):
        """Fill the output messages from ``message``; return None, or (reason, detail) to drop."""
        names = tuple(message.name)
        index = self._index_cache.get(names)
        if index is None:
            index = self._index(names)
        if index.__class__ is tuple:
            return index
        count = len(names)
        position = message.position
        velocity = message.velocity
        if len(position) != count:
            return 'length_mismatch', f'{len(position)} positions for {count} names'
        if len(velocity) != count and len(velocity):
            return 'length_mismatch', f'{len(velocity)} velocities for {count} names'
        if len(message.effort) != count and len(message.effort):
            return 'length_mismatch', f'{len(message.effort)} efforts for {count} names'
        q = self.q
        qd = self.qd
        # One compiled call per step: a control loop meets this code with cold caches, where
        # every extra numpy call costs microseconds.
        if not gather_finite(position, index, q):
            return 'non_finite', f'non-finite position: {q.tolist()}'
        source = self.velocity_source
        if source == 'message':
            if not count or not len(velocity):
                return 'missing_velocity', 'empty velocity (velocity_source is message)'
            if not gather_finite(velocity, index, qd):
                return 'non_finite', f'non-finite velocity: {qd.tolist()}'
        if self.differentiating:
            stamp = message.header.stamp
            self.reset = differentiator.step(stamp.sec * 1_000_000_000 + stamp.nanosec)
        velocity_valid = True
        if source == 'differentiate':
            np.copyto(qd, differentiator.velocity(q))
            velocity_valid = differentiator.velocity_ready
            if not np.isfinite(qd).all():  # finite positions can still differ by > 1e308
                return 'non_finite', f'non-finite differentiated velocity: {qd.tolist()}'
        if self.differentiate_acceleration:
            qdd = differentiator.acceleration(qd, velocity_valid)
        else:
            qdd = self.zeros
        clipped = saturated_inverse_dynamics(
            self.packed, self.gravity, q, qd if self.include_coriolis else self.zeros, qdd,
            self.limits, self.effort, self.clipped)
        if clipped < 0:
            return 'non_finite_effort', f'efforts overflowed: {self.effort.tolist()}'
        self.saturated = self.clipped if clipped else None
        np.copyto(self.command, self.effort)
        if self.differentiating:
            differentiator.commit()
        return None


@dataclass(frozen=True)
class _Configuration:
    """A validated set of parameters: node options and the model (None: no model yet)."""

    options: Mapping[str, Any]
    values: Mapping[str, Any]
    model: Optional[RobotModel]


class InverseDynamicsNode(Node):
    """Publish joint efforts tau = M(q) qdd + C(q, qd) qd + g(q) for every JointState."""

    def __init__(self, *, parameter_files=(), **kwargs):
        """
        Declare the parameters, build the model and create the topics.

        :param parameter_files: the ``--params-file`` arguments of the process, if known: when
            none of their parameters reaches this node (a top-level key that does not match
            the node's name or namespace), that is an error, not a reason to use the default
            robot.
        :param kwargs: passed to :class:`rclpy.node.Node` (``context``, ``parameter_overrides``,
            ``namespace``, ``cli_args``, ...).
        :raises ConfigError: if the parameters do not describe a valid configuration.
        """
        super().__init__(NODE_NAME, **kwargs)
        try:
            self._setup(tuple(parameter_files) + _parameter_files(kwargs.get('cli_args') or ()))
        except BaseException:
            self.destroy_node()
            raise

    # Start-up ------------------------------------------------------------------------------

    def _setup(self, parameter_files):
        self._source = self.get_fully_qualified_name()
        self._drops = dict.fromkeys(DROP_REASONS, 0)
        self._resets = dict.fromkeys(RESET_REASONS, 0)
        self._saturations: Dict[str, int] = {}
        self._log_after: Dict[str, float] = {}  # warning key -> monotonic time it may log again
        self._received = 0
        self._published = 0
        self._period = {'start': time.monotonic(), 'received': 0, 'published': 0,
                        'dropped': 0, 'saturated': 0, 'compute_ns': 0, 'compute_max_ns': 0}
        self._logged_warnings = set()
        self._description = None
        self._descriptions = {'accepted': 0, 'rejected': 0}
        self._pipeline = None
        self._differentiator = None
        self._pending = None
        self._diagnostics_timer = None
        self._logger = self.get_logger()
        self._option_names = tuple(option.name for option in NODE_OPTIONS)

        # Overrides are what --params-file, -p and parameter_overrides gave this node.
        overrides = {name: _plain(parameter.value)
                     for name, parameter in self._parameter_overrides.items()}
        source = overrides.get('model_source', 'parameters')
        defaults = {}
        if source == 'parameters' and 'joints' not in overrides:
            if parameter_files and not model_parameter_names(overrides) and not any(
                    name in overrides for name in self._option_names):
                raise ConfigError(
                    f'{", ".join(parameter_files)}: no parameter applies to node {self._source}'
                    f' (its top-level key must be {NODE_NAME}, {self._source}, /**/{NODE_NAME}'
                    f' or /**; {NODE_NAME} alone does not match a namespaced node)')
            path = default_parameters_file()
            defaults = load_parameters_file(path, NODE_NAME)
            self._logger.info(f'no joints parameter given: using the embedded default robot '
                              f'{path}')
        values = dict(defaults)
        values.update(overrides)
        self._declare_options(values)
        if self.get_parameter('model_source').value == 'parameters':
            names = model_parameter_names(values)
        else:
            names = ['gravity']
            ignored = [name for name in model_parameter_names(values) if name != 'gravity']
            if ignored:
                self._logger.warning(f'model_source is robot_description: ignoring the model '
                                     f'parameters {", ".join(ignored)}')
        values.setdefault('gravity', list(DEFAULT_GRAVITY))
        if 'gravity' not in names:
            names.append('gravity')
        for name in names:
            # The joint list fixes the order of effort_commands, which a controller reads by
            # position: changing it under a running controller would swap its joints.
            self._declare(name, values[name], ParameterDescriptor(
                description=_model_description(name), dynamic_typing=True,
                read_only=name == 'joints'))
        self._model_names = tuple(names)
        configuration = self._configure(self._current_values())
        self._install(configuration)

        overridable = QoSOverridingOptions.with_default_policies()
        self._torques_publisher = self.create_publisher(
            JointState, 'joint_torques', OUTPUT_QOS, qos_overriding_options=overridable)
        self._commands_publisher = self.create_publisher(
            Float64MultiArray, 'effort_commands', OUTPUT_QOS, qos_overriding_options=overridable)
        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, '/diagnostics', QoSProfile(
                depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self._joint_states = self.create_subscription(
            JointState, 'joint_states', self._on_joint_state, INPUT_QOS,
            qos_overriding_options=overridable)
        if configuration.options['model_source'] == 'robot_description':
            latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._description_subscription = self.create_subscription(
                String, 'robot_description', self._on_robot_description, latched)
        self._restart_diagnostics_timer(configuration.options['diagnostics_period'])

        self._float_options = frozenset(
            option.name for option in NODE_OPTIONS if isinstance(option.default, float))
        self.add_pre_set_parameters_callback(self._coerce_parameters)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        options = configuration.options
        self._logger.info(
            f'subscribed to {self._joint_states.topic_name}, publishing '
            f'{self._torques_publisher.topic_name} and {self._commands_publisher.topic_name}; '
            f'velocity_source {options["velocity_source"]}, acceleration_source '
            f'{options["acceleration_source"]}')

    def _declare(self, name: str, value, descriptor: ParameterDescriptor):
        try:
            self.declare_parameter(name, value, descriptor, ignore_override=True)
        except (TypeError, ValueError, InvalidParameterException, InvalidParameterTypeException,
                InvalidParameterValueException) as error:
            raise ConfigError(f'{self._source}: {name}: cannot be a ROS parameter: '
                              f'{error}'.replace('\n', ' ')) from error

    def _declare_options(self, values: Mapping[str, Any]):
        for option in NODE_OPTIONS:
            try:
                value = option.check(values.get(option.name, option.default))
            except ValueError as error:
                raise ConfigError(f'{self._source}: {error}') from error
            constraints = []
            if option.choices:
                constraints.append(f'one of: {", ".join(option.choices)}')
            if option.minimum is not None:
                constraints.append(f'>= {option.minimum}')
            self._declare(option.name, value, ParameterDescriptor(
                description=option.description, read_only=option.read_only,
                additional_constraints='; '.join(constraints)))

    # Configuration ----------------------------------------------------------------------------

    def _current_values(self) -> Dict[str, Any]:
        names = [option.name for option in NODE_OPTIONS] + list(self._model_names)
        return {name: _plain(self.get_parameter(name).value) for name in names}

    def _configure(self, values: Mapping[str, Any],
                   description: Optional[str] = None) -> _Configuration:
        """Return a validated configuration of all parameter values; raise ValueError if bad."""
        options = {option.name: option.check(values[option.name]) for option in NODE_OPTIONS}
        if options['model_source'] == 'parameters':
            model = model_from_parameters(
                {name: values[name] for name in self._model_names if name in values},
                self._source)
        else:
            gravity = self._gravity(values.get('gravity', list(DEFAULT_GRAVITY)))
            description = self._description if description is None else description
            model = None
            if description is not None:
                model = model_from_urdf(description, options['base_link'] or None,
                                        options['tip_link'] or None, gravity=gravity,
                                        source='robot_description')
        return _Configuration(options=options, values=dict(values), model=model)

    def _gravity(self, value):
        try:
            gravity = [] if isinstance(value, (str, bytes)) else [float(item) for item in value]
        except (TypeError, ValueError):
            gravity = []
        if len(gravity) != 3 or not all(math.isfinite(item) for item in gravity):
            raise ConfigError(f'{self._source}: gravity: must be a list of 3 finite numbers '
                              f'[m/s^2], got {value!r}')
        return tuple(gravity)

    def _install(self, configuration: _Configuration):
        """Make ``configuration`` the one the next message uses (callbacks run one at a time)."""
        old = getattr(self, '_configuration', None)
        options = configuration.options
        model = configuration.model
        if model is not None:
            for warning in model_warnings(model):
                if warning not in self._logged_warnings:
                    self._logged_warnings.add(warning)
                    self._logger.warning(warning)
            if old is None or old.model is None or old.model.joint_names != model.joint_names:
                self._logger.info(f'model from {model.source}: {model.dof} joints '
                                  f'({", ".join(model.joint_names)})')
        restart = (
            self._differentiator is None or old is None or old.model is None or model is None
            or old.model.joint_names != model.joint_names
            or any(old.options[name] != options[name]
                   for name in ('velocity_source', 'acceleration_source', 'include_inertia')))
        if model is not None and restart:
            self._differentiator = Differentiator(
                model.dof, options['acceleration_filter_hz'], options['max_stamp_gap'])
        elif self._differentiator is not None:
            self._differentiator.configure(options['acceleration_filter_hz'],
                                           options['max_stamp_gap'])
        self._configuration = configuration
        self._pipeline = None if model is None else _Pipeline(model, options)
        if old is not None and old.options['diagnostics_period'] != options['diagnostics_period']:
            self._restart_diagnostics_timer(options['diagnostics_period'])

    def _coerce_parameters(self, parameters):
        # `ros2 param set max_stamp_gap 1` sends an integer; the option is a double.
        return [Parameter(parameter.name, Parameter.Type.DOUBLE, float(parameter.value))
                if parameter.name in self._float_options
                and parameter.type_ == Parameter.Type.INTEGER else parameter
                for parameter in parameters]

    def _validate_parameters(self, parameters) -> SetParametersResult:
        values = self._current_values()
        managed = set(values)
        self._pending = None
        if not any(parameter.name in managed for parameter in parameters):
            return SetParametersResult(successful=True)  # ROS's own parameters (use_sim_time)
        for parameter in parameters:
            if parameter.name not in managed:
                continue
            if parameter.type_ == Parameter.Type.NOT_SET:
                return SetParametersResult(
                    successful=False, reason=f'{parameter.name}: cannot be deleted')
            values[parameter.name] = _plain(parameter.value)
        try:
            configuration = self._configure(values)
        except ValueError as error:  # ConfigError, or an option's ValueError
            return SetParametersResult(successful=False, reason=str(error))
        except Exception as error:  # a value nobody foresaw must not take the node down
            return SetParametersResult(successful=False,
                                       reason=f'{type(error).__name__}: {error}')
        self._pending = (parameters, configuration)
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters):
        pending, self._pending = self._pending, None
        if pending is None or pending[0] is not parameters:
            return
        self._install(pending[1])
        changed = ', '.join(f'{parameter.name}={parameter.value!r}' for parameter in parameters)
        self._logger.info(f'parameters changed: {changed}')

    def _on_robot_description(self, message: String):
        had_model = self._pipeline is not None
        try:
            configuration = self._configure(self._configuration.values, description=message.data)
        except Exception as error:  # a bad description must never stop the node
            self._descriptions['rejected'] += 1
            keeping = 'keeping the previous model' if had_model else 'still no model'
            self._logger.error(f'robot_description rejected ({keeping}): {error}')
            return
        self._descriptions['accepted'] += 1
        self._description = message.data
        self._install(configuration)

    # Hot path ---------------------------------------------------------------------------------

    def _on_joint_state(self, message: JointState):
        start = time.perf_counter_ns()
        period = self._period
        period['received'] += 1
        self._received += 1
        pipeline = self._pipeline
        if pipeline is None:
            self._drop('no_model', 'no robot model yet (waiting for robot_description)')
            return
        differentiator = self._differentiator
        try:
            problem = pipeline.compute(message, differentiator)
        except Exception as error:  # a bug must not take the control loop down
            problem = ('internal_error', f'{type(error).__name__}: {error}')
        if problem is not None:
            self._drop(*problem)
            return
        if pipeline.reset is not None:
            self._resets[pipeline.reset] += 1
            self._logger.warning(
                f'header stamps ({pipeline.reset}): differentiation restarted; resets so far: '
                f'{self._resets}', throttle_duration_sec=WARNING_PERIOD)
        if pipeline.saturated is not None:
            self._saturate(pipeline)
        torques = pipeline.torques
        torques.header = message.header
        elapsed = time.perf_counter_ns() - start
        try:
            self._torques_publisher.publish(torques)
            self._commands_publisher.publish(pipeline.commands)
        except _RCLError:
            if self.context.ok():
                raise
            return  # a signal shut the context down while this message was in flight
        self._published += 1
        period['published'] += 1
        period['compute_ns'] += elapsed
        if elapsed > period['compute_max_ns']:
            period['compute_max_ns'] = elapsed

    def _due(self, key: str) -> bool:
        """Return whether the warning ``key`` may be logged now (once per WARNING_PERIOD)."""
        # Throttled here, before the message is formatted: a flood of bad or saturated
        # messages at 1 kHz must not pay for text that is then thrown away.
        now = time.monotonic()
        if now < self._log_after.get(key, 0.0):
            return False
        self._log_after[key] = now + WARNING_PERIOD
        return True

    def _drop(self, reason: str, detail: str):
        self._drops[reason] += 1
        self._period['dropped'] += 1
        if self._due(reason):
            counts = ', '.join(f'{name} {count}' for name, count in self._drops.items() if count)
            log = self._logger.error if reason == 'internal_error' else self._logger.warning
            log(f'dropped a joint_states message ({reason}): {detail}; dropped so far: {counts}')

    def _saturate(self, pipeline: _Pipeline):
        self._period['saturated'] += 1
        joints = [pipeline.joint_names[i] for i in np.flatnonzero(pipeline.saturated)]
        for name in joints:
            self._saturations[name] = self._saturations.get(name, 0) + 1
        if self._due('saturated'):
            self._logger.warning(
                f'efforts saturated at the effort limits: {", ".join(joints)}; saturations so '
                f'far: {self._saturations}')

    # Diagnostics ------------------------------------------------------------------------------

    def _restart_diagnostics_timer(self, period: float):
        if self._diagnostics_timer is not None:
            self.destroy_timer(self._diagnostics_timer)
            self._diagnostics_timer = None
        if period > 0.0:
            self._diagnostics_timer = self.create_timer(period, self._publish_diagnostics)

    @property
    def drop_counts(self) -> Dict[str, int]:
        """Return the number of dropped joint_states messages per reason (a copy)."""
        return dict(self._drops)

    @property
    def reset_counts(self) -> Dict[str, int]:
        """Return how often differentiation restarted, per stamp fault (a copy)."""
        return dict(self._resets)

    @property
    def saturation_counts(self) -> Dict[str, int]:
        """Return per joint how many published messages were saturated (a copy)."""
        return dict(self._saturations)

    @property
    def description_counts(self) -> Dict[str, int]:
        """Return how many robot_description messages were accepted and rejected (a copy)."""
        return dict(self._descriptions)

    @property
    def model(self) -> Optional[RobotModel]:
        """Return the model in use (None before a robot_description arrived)."""
        return self._configuration.model

    def diagnostic_status(self) -> DiagnosticStatus:
        """Return the status of the last period and the totals, and start a new period."""
        now = time.monotonic()
        period, self._period = self._period, {
            'start': now, 'received': 0, 'published': 0, 'dropped': 0, 'saturated': 0,
            'compute_ns': 0, 'compute_max_ns': 0}
        elapsed = max(now - period['start'], 1e-9)
        published = period['published']
        mean_us = period['compute_ns'] / published / 1e3 if published else 0.0
        configuration = self._configuration
        model = configuration.model
        status = DiagnosticStatus()
        status.name = f'{self._source}: inverse dynamics'
        status.hardware_id = model.source if model is not None else 'robot_description'
        if model is None:
            status.level = DiagnosticStatus.ERROR
            status.message = 'no robot model yet (waiting for robot_description)'
        elif period['dropped'] or period['saturated']:
            status.level = DiagnosticStatus.WARN
            status.message = (f'{period["dropped"]} inputs dropped, {period["saturated"]} '
                              'outputs saturated in the last period')
        else:
            status.level = DiagnosticStatus.OK
            status.message = 'ok'
        values = [
            ('input_rate_hz', f'{period["received"] / elapsed:.1f}'),
            ('output_rate_hz', f'{published / elapsed:.1f}'),
            ('compute_time_mean_us', f'{mean_us:.1f}'),
            ('compute_time_max_us', f'{period["compute_max_ns"] / 1e3:.1f}'),
            ('messages_received', str(self._received)),
            ('messages_published', str(self._published)),
        ]
        values += [(f'dropped.{reason}', str(count)) for reason, count in self._drops.items()]
        values += [(f'saturated.{name}', str(self._saturations.get(name, 0)))
                   for name in (model.joint_names if model is not None else ())]
        values += [(f'differentiation_resets.{reason}', str(count))
                   for reason, count in self._resets.items()]
        values += [('model_joints', ', '.join(model.joint_names) if model is not None else '')]
        if configuration.options['model_source'] == 'robot_description':
            values += [(f'robot_description.{key}', str(count))
                       for key, count in self._descriptions.items()]
        values += [(option.name, str(configuration.options[option.name]))
                   for option in NODE_OPTIONS]
        status.values = [KeyValue(key=key, value=value) for key, value in values]
        return status

    def _publish_diagnostics(self):
        message = DiagnosticArray()
        message.header.stamp = self.get_clock().now().to_msg()
        message.status = [self.diagnostic_status()]
        self._diagnostics_publisher.publish(message)


def _spin(node, stop: threading.Event):
    """
    Dispatch the node's callbacks until ``stop`` is set or the context shuts down.

    rclpy's EventsExecutor dispatches from C++ without rebuilding a wait set per callback: in
    the end-to-end benchmark it halves the node's CPU against the SingleThreadedExecutor. Its
    ``spin()`` dispatches nothing in rclpy 7.1.6, so it is driven by ``spin_once`` in a loop;
    the timeout bounds how long a stop request waits.
    """
    executor = EventsExecutor(context=node.context)
    executor.add_node(node)
    try:
        while node.context.ok() and not stop.is_set():
            executor.spin_once(timeout_sec=_SPIN_TIMEOUT)
    finally:
        executor.remove_node(node)
        executor.shutdown()


def main(args=None) -> int:
    """
    Run the node until SIGINT or SIGTERM.

    :param args: command-line arguments (default: ``sys.argv``), e.g. ``--ros-args
        --params-file config/seed_robot.yaml``.
    :return: the exit code: 0 after a clean shutdown (also when the signal arrives during
        start-up), 1 for an invalid configuration.
    """
    # SIGINT and SIGTERM only ask the loop to stop. rclpy's own handlers would raise
    # KeyboardInterrupt wherever Python happens to run, also inside the EventsExecutor while it
    # registers callbacks, which then aborts the process when the executor is destroyed.
    stop = threading.Event()
    previous = {number: signal.signal(number, lambda *_: stop.set())
                for number in (signal.SIGINT, signal.SIGTERM)}
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except _RCLError as error:
        print(f'inverse_dynamics_node: error: {error}', file=sys.stderr)
        return 1
    node = None
    try:
        node = InverseDynamicsNode(
            parameter_files=_parameter_files(sys.argv if args is None else args))
        _spin(node, stop)
    except ConfigError as error:
        print(f'inverse_dynamics_node: error: {error}', file=sys.stderr)
        return 1
    except ExternalShutdownException:
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for number, handler in previous.items():
            signal.signal(number, handler)
    return 0


if __name__ == '__main__':
    sys.exit(main())
