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
The inverse_dynamics ROS 2 node: joint states and planned trajectories in, joint efforts out.

Wiring only. ROS parameters -> :func:`inverse_dynamics.node.configuration.configure` (validated as
a whole) -> a :class:`~inverse_dynamics.node.joint_step.JointStep` that computes tau = M(q) qdd +
C(q, qd) qd + g(q) + tau_f (+ J^T w of a commanded tip wrench) for every accepted
``joint_states`` message into the reused output messages ``joint_torques``
(sensor_msgs/JointState, the input's header) and ``effort_commands``
(std_msgs/Float64MultiArray, model joint order), and a
:class:`~inverse_dynamics.node.trajectory_step.TrajectoryStep` that fills the efforts of every
``joint_trajectory`` and republishes it on ``joint_trajectory_with_effort``. With
``external_torques``, an :class:`~inverse_dynamics.node.joint_step.ObserverStep` estimates the
external efforts from each accepted message's efforts after its own efforts are out, and
publishes ``external_torques``, ``external_wrench`` and, when a collision starts or ends,
``collision`` (the ``~/reset_observer`` service starts it over). Counters, warnings and
``/diagnostics`` values come from :class:`~inverse_dynamics.node.joint_step.Statistics`.
Units: rad, m, s, N m, N.

With :mod:`inverse_dynamics.testing`, the only module of the package that imports rclpy and
message packages.
"""

import array
import signal
import sys
import threading
import time
from typing import Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import InertiaStamped, WrenchStamped
from inverse_dynamics.mathematics.compilation import (
    compile_in_background, compile_kernels, report_compiles)
from inverse_dynamics.mathematics.model import ConfigError, RobotModel
from inverse_dynamics.node.configuration import (
    change_notes, changed_configuration, check_options, configure, describe_model_parameter,
    payload_parameters, plain, startup_values, threshold_names)
from inverse_dynamics.node.joint_step import (
    InputWatchdog, JointStep, next_differentiator, ObserverStep, Statistics, TipWrench)
from inverse_dynamics.node.options import NODE_OPTIONS
from inverse_dynamics.node.trajectory_step import TrajectoryStep
from inverse_dynamics.robot_files.params_file import (
    NODE_NAME, parameter_file_arguments, read_parameters_file)
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
import rclpy
from rclpy.exceptions import (
    InvalidParameterException, InvalidParameterTypeException, InvalidParameterValueException)
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

# Best effort, so reliable and best-effort publishers both connect (the sensor-data profile),
# but 100 deep: at 1 kHz a 100 ms stall of this process loses nothing (depth 5 lost 0.5% in the
# benchmark, as much as a node doing no work at all). Both are overridable at start-up with the
# qos_overrides.<topic>.<publisher|subscription>.<policy> parameters.
INPUT_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT,
                       durability=DurabilityPolicy.VOLATILE)
OUTPUT_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
TRAJECTORY_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
COMMAND_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)  # tip_wrench
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
_SPIN_TIMEOUT = 0.1  # [s] longest wait of the executor loop before it checks for shutdown
# [s] how often the observer's outputs ask whether anyone subscribes: a message nobody receives
# is not serialized (about 20 us each), and a new subscriber waits at most this long.
_SUBSCRIBER_CHECK_PERIOD = 0.1
_ACK_TIMEOUT = 1.0  # [s] a last zero command waits this long for its subscribers at exit
_RCLError = rclpy_implementation.RCLError
_DECLARE_ERRORS = (TypeError, ValueError, InvalidParameterException,
                   InvalidParameterTypeException, InvalidParameterValueException)
# The joint list fixes the order of effort_commands, which a controller reads by position:
# changing it under a running controller would swap its joints.
_READ_ONLY_MODEL_PARAMETERS = ('joints',)


def _float_buffer(size: int) -> array.array:
    return array.array('d', bytes(8 * size))


class _Subscribed:
    """Whether a publisher has subscribers, asked at most every _SUBSCRIBER_CHECK_PERIOD."""

    __slots__ = ('publisher', 'count', 'checked')

    def __init__(self, publisher):
        self.publisher = publisher
        self.count = 0
        self.checked = -float('inf')

    def __call__(self, now: float) -> bool:
        if now - self.checked >= _SUBSCRIBER_CHECK_PERIOD:
            self.count = self.publisher.get_subscription_count()
            self.checked = now
        return self.count > 0


class InverseDynamicsNode(Node):
    """Publish joint efforts for every JointState, and fill them into planned trajectories."""

    def __init__(self, *, parameter_files=(), **kwargs):
        """
        Declare the parameters, build the model and create the topics.

        :param parameter_files: the ``--params-file`` arguments of the process, if known: one
            whose entries reach no parameter of this node (no top-level key matches the node's
            name and namespace) is an error, not a reason to use the default robot.
        :param kwargs: passed to :class:`rclpy.node.Node` (``context``, ``parameter_overrides``,
            ``namespace``, ``cli_args``, ...).
        :raises ConfigError: if the parameters do not describe a valid configuration.
        """
        super().__init__(NODE_NAME, **kwargs)
        files = tuple(parameter_files) + parameter_file_arguments(kwargs.get('cli_args') or ())
        try:
            self._setup(files)
        except BaseException:
            self.destroy_node()
            raise

    # Start-up ------------------------------------------------------------------------------

    def _setup(self, files):
        self._name = self.get_fully_qualified_name()
        self._logger = self.get_logger()
        self._statistics = Statistics()
        self._logged_warnings = set()
        self._description = None
        self._step = self._trajectory_step = None
        self._observer_step = None
        self._declaring = False
        self._differentiator = None
        self._configuration = None
        self._pending = None
        self._periodic = {}
        self._wrench = TipWrench()
        self._watchdog = InputWatchdog(time.monotonic())

        overrides = {name: parameter.value
                     for name, parameter in self._parameter_overrides.items()}
        startup = startup_values(overrides, files, self._name)
        for note in startup.notes:
            self._logger.info(note)
        for warning in startup.warnings:
            self._logger.warning(warning)
        self._source = startup.source
        self._model_names = startup.model_names
        self._declare_options(startup.values)
        for name in self._model_names:
            self._declare(name, startup.values[name], ParameterDescriptor(
                description=describe_model_parameter(name), dynamic_typing=True,
                read_only=name in _READ_ONLY_MODEL_PARAMETERS))
        # Before the first configuration, which may switch the observer on.
        self._external_publisher = self.create_publisher(JointState, 'external_torques',
                                                         OUTPUT_QOS)
        self._external_wrench_publisher = self.create_publisher(WrenchStamped, 'external_wrench',
                                                                OUTPUT_QOS)
        self._collision_publisher = self.create_publisher(Bool, 'collision', LATCHED_QOS)
        self._external_subscribed = _Subscribed(self._external_publisher)
        self._external_wrench_subscribed = _Subscribed(self._external_wrench_publisher)
        configuration = configure(self._current_values(), self._model_names, self._source)
        # The joint_states path compiles now (after an install only; each kernel says so), the
        # tip wrench and trajectory paths meanwhile in a process of their own.
        report_compiles(self._logger.info)
        compile_kernels(['joint states'])
        compile_in_background(['tip wrench', 'trajectories'])
        self._install(configuration)
        # From here on, errors are about live changes of this node's parameters.
        self._source = self._name

        overridable = QoSOverridingOptions.with_default_policies()
        publish, subscribe = self.create_publisher, self.create_subscription
        self._torques_publisher = publish(JointState, 'joint_torques', OUTPUT_QOS,
                                          qos_overriding_options=overridable)
        self._commands_publisher = publish(Float64MultiArray, 'effort_commands', OUTPUT_QOS,
                                           qos_overriding_options=overridable)
        self._trajectory_publisher = publish(JointTrajectory, 'joint_trajectory_with_effort',
                                             TRAJECTORY_QOS)
        self._diagnostics_publisher = publish(DiagnosticArray, '/diagnostics', QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self._joint_states = subscribe(JointState, 'joint_states', self._on_joint_state,
                                       INPUT_QOS, qos_overriding_options=overridable)
        subscribe(JointTrajectory, 'joint_trajectory', self._on_trajectory, TRAJECTORY_QOS)
        subscribe(WrenchStamped, 'tip_wrench', self._on_tip_wrench, COMMAND_QOS)
        subscribe(InertiaStamped, 'payload', self._on_payload, LATCHED_QOS)
        self.create_service(Trigger, '~/reset_observer', self._on_reset_observer)
        if configuration.options['model_source'] == 'robot_description':
            subscribe(String, 'robot_description', self._on_robot_description, LATCHED_QOS)
        self._restart_timers(None, configuration.options)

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
        except _DECLARE_ERRORS as error:
            raise ConfigError(f'{self._source}: {name}: cannot be a ROS parameter: '
                              f'{error}'.replace('\n', ' ')) from error

    def _declare_options(self, values):
        checked = check_options(values, self._source)
        for option in NODE_OPTIONS:
            # Typed by the option's own check, not by rclpy's, whose refusal of a wrong type
            # does not name the parameter.
            self._declare(option.name, checked[option.name], ParameterDescriptor(
                description=option.description, read_only=option.read_only,
                additional_constraints=option.constraints, dynamic_typing=True))

    # Configuration ----------------------------------------------------------------------------

    def _current_values(self):
        names = [option.name for option in NODE_OPTIONS] + list(self._model_names)
        return {name: plain(self.get_parameter(name).value) for name in names}

    def _install(self, configuration):
        """Make ``configuration`` the one the next message uses (callbacks run one at a time)."""
        old = self._configuration
        options, model = configuration.options, configuration.model
        information, warnings = change_notes(old, configuration, self._logged_warnings)
        for line in warnings:
            self._logger.warning(line)
        for line in information:
            self._logger.info(line)
        self._differentiator = next_differentiator(self._differentiator, old, configuration)
        self._configuration = configuration
        self._step = None if model is None else self._make_step(model, options)
        self._trajectory_step = None if model is None else TrajectoryStep(model, options)
        self._install_observer(model, options)
        if old is not None:
            self._restart_timers(old.options, options)

    def _make_step(self, model: RobotModel, options) -> JointStep:
        # The messages are published again and again; the step writes straight into their
        # array.array fields (read back after assignment: the setters copy), so a message
        # costs no allocation of its own.
        torques = JointState()
        torques.name = list(model.joint_names)
        torques.position = _float_buffer(model.dof)
        torques.velocity = _float_buffer(model.dof)
        torques.effort = _float_buffer(model.dof)
        commands = Float64MultiArray()
        commands.data = _float_buffer(model.dof)
        step = JointStep(model, options, torques.position, torques.velocity, torques.effort,
                         commands.data)
        self._torques, self._commands = torques, commands
        return step

    def _install_observer(self, model: Optional[RobotModel], options):
        """Start, keep (same dynamics: the estimate goes on) or stop the observer."""
        previous = self._observer_step
        if model is None or not options['external_torques']:
            self._observer_step = None
            if previous is not None:
                self._logger.info('external torques off (external_torques is false)')
                if previous.detector.active:
                    self._publish_collision(False)
            return
        compile_kernels(['observer'])  # after an install only: says so, in the node's log
        external = JointState()
        external.name = list(model.joint_names)
        external.effort = _float_buffer(model.dof)
        step = ObserverStep(model, options, external.effort, previous)
        wrench = WrenchStamped()
        wrench.header.frame_id = step.frame
        self._external, self._external_wrench = external, wrench
        self._observer_step = step
        if previous is None or step.observer is not previous.observer:
            self._logger.info(
                f'external torques on: observer gain {options["observer_gain"]:g} 1/s, '
                f'wrench at {step.frame}; collision thresholds '
                + ', '.join(f'{name} {limit:g}' for name, limit
                            in zip(model.joint_names, model.collision_thresholds)))
            self._publish_collision(False)

    def _publish_collision(self, active: bool):
        self._collision_publisher.publish(Bool(data=active))

    def _coerce_parameters(self, parameters):
        # `ros2 param set max_stamp_gap 1` sends an integer; the option is a double.
        return [Parameter(parameter.name, Parameter.Type.DOUBLE, float(parameter.value))
                if parameter.name in self._float_options
                and parameter.type_ == Parameter.Type.INTEGER else parameter
                for parameter in parameters]

    def _validate_parameters(self, parameters) -> SetParametersResult:
        if self._declaring:
            self._pending = None
            return SetParametersResult(successful=True)
        changes = [(parameter.name, None if parameter.type_ == Parameter.Type.NOT_SET
                    else parameter.value) for parameter in parameters]
        configuration, reason = changed_configuration(
            self._current_values(), changes, self._model_names, self._source, self._description)
        self._pending = None if configuration is None else (parameters, configuration)
        return SetParametersResult(successful=reason is None, reason=reason or '')

    def _apply_parameters(self, parameters):
        pending, self._pending = self._pending, None
        if pending is None or pending[0] is not parameters:
            return
        self._install(pending[1])
        changed = ', '.join(f'{parameter.name}={parameter.value!r}' for parameter in parameters)
        self._logger.info(f'parameters changed: {changed}')
        links = any(parameter.name in ('base_link', 'tip_link') for parameter in parameters)
        if self._description is None and links:
            self._logger.info('no robot_description received yet: base_link and tip_link '
                              'will be checked and used when one arrives')

    def _on_robot_description(self, message: String):
        had_model = self._step is not None
        try:
            configuration = configure(self._current_values(), self._model_names, self._source,
                                      message.data)
        except Exception as error:  # a bad description must never stop the node
            self._statistics.descriptions['rejected'] += 1
            if had_model:
                self._logger.error(f'robot_description rejected (keeping the previous model): '
                                   f'{error}')
            else:
                # Held, so that a base_link or tip_link change converts it again.
                self._description = message.data
                self._logger.error(f'robot_description rejected (still no model): {error}; '
                                   'a base_link or tip_link change converts it again')
            return
        self._description = message.data
        self._install(configuration)
        self._declare_thresholds(configuration.model)
        self._statistics.descriptions['accepted'] += 1  # counted once it is in use

    def _declare_thresholds(self, model: RobotModel):
        # A URDF has no collision thresholds: each of its joints gets a parameter (0: does not
        # trigger) to set live, unless one was given at start-up.
        new = [name for name in threshold_names(model) if name not in self._model_names]
        self._declaring = True  # their value 0 is the model's already: nothing to validate
        try:
            for name in new:
                self._declare(name, 0.0, ParameterDescriptor(
                    description=describe_model_parameter(name), dynamic_typing=True))
        finally:
            self._declaring = False
        self._model_names = tuple(sorted(set(self._model_names).union(new)))

    def _on_payload(self, message: InertiaStamped):
        # The same path as `ros2 param set`: validated with the whole model, applied
        # atomically, and the parameters then show the payload in use.
        values = payload_parameters(message)
        if all(self.has_parameter(name) and plain(self.get_parameter(name).value) == value
               for name, value in values.items()):
            # The payload in use already (a gripper republishing it at its rate): nothing to
            # change, validate or log.
            self._statistics.payloads['accepted'] += 1
            return
        parameters = [Parameter(name, value=value) for name, value in values.items()]
        result = self.set_parameters_atomically(parameters)
        if result.successful:
            self._statistics.payloads['accepted'] += 1
        else:
            self._error(self._statistics.reject_payload(result.reason))

    # Hot path ---------------------------------------------------------------------------------

    def _on_joint_state(self, message: JointState):
        start = time.perf_counter_ns()
        statistics = self._statistics
        statistics.received_one()
        step = self._step
        if step is None:
            self._warn(statistics.drop('no_model',
                                       'no robot model yet (waiting for robot_description)'))
            return
        options = self._configuration.options
        wrench = self._wrench_in_force(options)
        try:
            problem = step.compute(message, self._differentiator, wrench)
        except Exception as error:  # a bug must not take the control loop down
            problem = ('internal_error', f'{type(error).__name__}: {error}')
        if problem is not None:
            self._log_drop(problem[0], statistics.drop(*problem))
            return
        self._watchdog.accepted(time.monotonic())
        if step.reset is not None:
            self._warn(statistics.reset(step.reset))
        if step.saturated is not None:
            self._warn(statistics.saturate(step.joint_names, step.saturated))
        if options['enabled']:
            torques = self._torques
            torques.header = message.header
            elapsed = time.perf_counter_ns() - start
            if self._publish_efforts():
                statistics.published_one(elapsed)
        if self._observer_step is not None:
            self._observe(self._observer_step, message, step)

    def _observe(self, observer: ObserverStep, message: JointState, step: JointStep):
        """Estimate the external efforts of an accepted message; publish them (after tau)."""
        statistics = self._statistics
        try:
            problem = observer.compute(message, step.index, step.q, step.qd)
        except Exception as error:  # a bug must not take the control loop down
            problem = ('internal_error', f'{type(error).__name__}: {error}')
        if problem is not None:
            self._log_drop(problem[0], statistics.skip_observer(*problem))
            return
        if observer.restart is not None:
            self._warn(statistics.observer_restart(observer.restart))
        now = time.monotonic()
        try:
            if self._external_subscribed(now):
                external = self._external
                external.header = message.header
                self._external_publisher.publish(external)
            if self._external_wrench_subscribed(now):
                wrench = self._external_wrench
                wrench.header.stamp = message.header.stamp
                values = observer.compute_wrench(step.q)
                force, torque = wrench.wrench.force, wrench.wrench.torque
                force.x, force.y, force.z = float(values[0]), float(values[1]), float(values[2])
                torque.x, torque.y, torque.z = (float(values[3]), float(values[4]),
                                                float(values[5]))
                self._external_wrench_publisher.publish(wrench)
        except _RCLError:
            if self.context.ok():
                raise
            return  # a signal shut the context down while this message was in flight
        statistics.estimated(observer.detector.largest)
        if observer.change is not None:
            self._publish_collision(observer.detector.active)
            if observer.change == 'started':
                self._logger.warning(f'collision: {observer.detector.current.describe()}')

    def _on_reset_observer(self, request, response):
        step = self._observer_step
        if step is None:
            response.success = False
            response.message = 'external_torques is false: no observer runs'
            return response
        if step.reset():
            self._publish_collision(False)
        response.success = True
        response.message = ('external-torque observer reset: it starts over at the next '
                            'joint_states message')
        self._logger.info(response.message)
        return response

    def _wrench_in_force(self, options) -> Optional[TipWrench]:
        wrench = self._wrench
        if wrench.received_at is None or not options['include_wrench']:
            return None
        if wrench.active(time.monotonic(), options['wrench_timeout']):
            return wrench
        wrench.received_at = None
        self._statistics.wrenches['expired'] += 1
        self._logger.warning(f'tip wrench expired (not renewed within wrench_timeout '
                             f'{options["wrench_timeout"]:g} s): no longer added')
        return None

    def _publish_efforts(self) -> bool:
        try:
            self._torques_publisher.publish(self._torques)
            self._commands_publisher.publish(self._commands)
        except _RCLError:
            if self.context.ok():
                raise
            return False  # a signal shut the context down while this message was in flight
        return True

    def _on_trajectory(self, message: JointTrajectory):
        statistics = self._statistics
        statistics.trajectories['received'] += 1
        step = self._trajectory_step
        try:
            problem = ('no_model', 'no robot model yet (waiting for robot_description)') \
                if step is None else step.compute(message)
        except Exception as error:  # a bug must not take the node down
            problem = ('internal_error', f'{type(error).__name__}: {error}')
        if problem is not None:
            self._log_drop(problem[0], statistics.drop_trajectory(*problem))
            return
        statistics.trajectories['missing_acceleration'] += step.missing_acceleration
        statistics.trajectories['saturated_efforts'] += step.saturated
        if self._configuration.options['enabled']:
            self._trajectory_publisher.publish(message)
            statistics.trajectories['published'] += 1

    def _on_tip_wrench(self, message: WrenchStamped):
        problem = self._wrench.take(self._configuration.model, message, time.monotonic())
        if problem is None:
            self._statistics.wrenches['accepted'] += 1
        else:
            self._error(self._statistics.reject_wrench(problem))

    def _check_input(self):
        options = self._configuration.options
        if not self._watchdog.check(time.monotonic(), options['input_timeout']):
            return
        self._logger.error(f'stale input: no joint_states accepted for more than '
                           f'{options["input_timeout"]:g} s (timeout_action '
                           f'{options["timeout_action"]})')
        if options['timeout_action'] == 'zero':
            self.publish_zero_command()

    def publish_zero_command(self) -> bool:
        """
        Publish one zero effort command on ``effort_commands`` and ``joint_torques``.

        What ``timeout_action: zero`` does on a stale input and at shutdown, so that a
        ``forward_command_controller`` does not hold a stale effort.

        :return: whether it was published (a model exists and ``enabled`` is true).
        """
        if self._step is None or not self._configuration.options['enabled']:
            return False
        self._step.effort[:] = 0.0
        self._step.command[:] = 0.0
        self._torques.header.stamp = self.get_clock().now().to_msg()
        return self._publish_efforts()

    def wait_for_outputs(self, timeout: float = _ACK_TIMEOUT):
        """Wait until the subscribers of the effort outputs have what was published."""
        for publisher in (self._torques_publisher, self._commands_publisher):
            publisher.wait_for_all_acked(rclpy.duration.Duration(seconds=timeout))

    def _log_drop(self, reason: str, warning: Optional[str]):
        if warning is not None:
            (self._logger.error if reason == 'internal_error' else self._logger.warning)(warning)

    def _warn(self, warning: Optional[str]):
        if warning is not None:
            self._logger.warning(warning)

    def _error(self, error: Optional[str]):
        if error is not None:
            self._logger.error(error)

    # Diagnostics ------------------------------------------------------------------------------

    def _restart_timers(self, old, options):
        """Start, stop or retime the diagnostics and input-watchdog timers after a change."""
        for name, period, callback in (
                ('diagnostics_period', options['diagnostics_period'], self._publish_diagnostics),
                ('input_timeout', options['input_timeout'] / 4.0, self._check_input)):
            if old is not None and old[name] == options[name]:
                continue
            if name in self._periodic:
                self.destroy_timer(self._periodic.pop(name))
            if period > 0.0:
                self._periodic[name] = self.create_timer(period, callback)
        if old is not None and old['input_timeout'] != options['input_timeout']:
            self._watchdog.accepted(time.monotonic())  # a new timeout counts from now

    @property
    def statistics(self) -> Statistics:
        """Return the node's live counters and diagnostics values."""
        return self._statistics

    @property
    def model(self) -> Optional[RobotModel]:
        """Return the model in use (None before a robot_description arrived)."""
        return self._configuration.model

    @property
    def configuration(self):
        """Return the configuration in use (options and model)."""
        return self._configuration

    def diagnostic_status(self) -> DiagnosticStatus:
        """Return the status of the last period and the totals, and start a new period."""
        configuration = self._configuration
        differentiator = self._differentiator
        wrench = self._wrench if self._wrench.received_at is not None else None
        observer = self._observer_step
        level, text, values = self._statistics.report(
            configuration.model, configuration.options,
            None if differentiator is None else differentiator.gap_limit,
            stale=self._watchdog.stale, wrench=wrench,
            detector=None if observer is None else observer.detector)
        return diagnostic_status(
            f'{self._name}: inverse dynamics',
            configuration.model.source if configuration.model is not None
            else 'robot_description', level, text, values)

    def _publish_diagnostics(self):
        publish_diagnostics(self, self._diagnostics_publisher, self.diagnostic_status())


def diagnostic_status(name: str, hardware_id: str, level: int, text: str,
                      values) -> DiagnosticStatus:
    """
    Return a ``diagnostic_msgs/DiagnosticStatus`` (this node's, and simulate_arm's).

    :param name: the status name.
    :param hardware_id: what it is about (the robot file).
    :param level: OK, WARN or ERROR (0, 1, 2).
    :param text: the message.
    :param values: (key, value) pairs of strings.
    """
    status = DiagnosticStatus(name=name, hardware_id=hardware_id, level=bytes([level]),
                              message=text)
    status.values = [KeyValue(key=key, value=value) for key, value in values]
    return status


def publish_diagnostics(node: Node, publisher, status: DiagnosticStatus):
    """Publish ``status`` on ``publisher`` as a DiagnosticArray stamped with ``node``'s clock."""
    message = DiagnosticArray()
    message.header.stamp = node.get_clock().now().to_msg()
    message.status = [status]
    publisher.publish(message)


def spin(node: Node, stop: Optional[threading.Event] = None):
    """
    Dispatch the node's callbacks until ``stop`` is set or the node's context shuts down.

    rclpy's EventsExecutor dispatches from C++ without rebuilding a wait set per callback: in
    the end-to-end benchmark it halves the node's CPU against the SingleThreadedExecutor. Its
    ``spin()`` dispatches nothing in rclpy 7.1.6, so it is driven by ``spin_once`` in a loop;
    the timeout bounds how long a stop request waits.

    :param node: the node (any rclpy node).
    :param stop: an event that ends the loop when set (None: only shutdown ends it).
    """
    executor = EventsExecutor(context=node.context)
    executor.add_node(node)
    try:
        spin_until(executor, node.context, stop)
    finally:
        executor.remove_node(node)
        executor.shutdown()


def spin_until(executor, context, stop: Optional[threading.Event] = None):
    """
    Drive ``executor`` by ``spin_once`` until ``stop`` is set or ``context`` shuts down.

    :param executor: an rclpy executor with its nodes added (an EventsExecutor, see
        :func:`spin`).
    :param context: the executor's context.
    :param stop: an event that ends the loop when set (None: only shutdown ends it).
    """
    while context.ok() and not (stop is not None and stop.is_set()):
        executor.spin_once(timeout_sec=_SPIN_TIMEOUT)


def main(args=None) -> int:
    """
    Run the node until SIGINT or SIGTERM.

    :param args: command-line arguments (default: ``sys.argv``), e.g. ``--ros-args
        --params-file config/seed_robot.yaml``.
    :return: the exit code: 0 after a clean shutdown (also when the signal arrives during
        start-up), 1 for an invalid configuration.
    """
    arguments = sys.argv if args is None else args
    # SIGINT and SIGTERM only ask the loop to stop. rclpy's own handlers would raise
    # KeyboardInterrupt wherever Python happens to run, also inside the EventsExecutor while it
    # registers callbacks, which then aborts the process when the executor is destroyed.
    stop = threading.Event()
    previous = {number: signal.signal(number, lambda *_: stop.set())
                for number in (signal.SIGINT, signal.SIGTERM)}
    node = None
    try:
        files = parameter_file_arguments(arguments)
        for path in files:  # before rcl parses them, which would say less
            read_parameters_file(path)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        node = InverseDynamicsNode(parameter_files=files)
        spin(node, stop)
        if (node.context.ok() and node.configuration.options['timeout_action'] == 'zero'
                and node.publish_zero_command()):
            node.wait_for_outputs()  # the last command must reach the controller
    except (ConfigError, _RCLError) as error:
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
