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
The simulate_arm ROS 2 node: the arm of a robot file, simulated by MuJoCo in real time.

Wiring only. The robot comes from the same parameters as the inverse_dynamics node's (a
``--params-file`` robot file, or a URDF on ``robot_description``); the node's own parameters
are :data:`~inverse_dynamics.node.arm_step.SIMULATION_PARAMETERS`. A thread steps an
:class:`~inverse_dynamics.node.arm_step.ArmDriver` at ``rate_hz`` against the monotonic clock
and publishes ``joint_states`` (position, velocity and the applied effort, model order) after
every step; the executor's callbacks hand it ``effort_commands`` (std_msgs/Float64MultiArray,
model order, as ros2_control's forward_command_controller takes them), ``joint_efforts``
(sensor_msgs/JointState, efforts by name) and ``external_wrench`` (geometry_msgs/WrenchStamped
on the link ``header.frame_id``, in its axes, at its origin). ``/diagnostics`` reports missed
deadlines, command timeouts and dropped inputs. Units: s, rad, m, N m, N.

With the inverse_dynamics node's module and :mod:`inverse_dynamics.testing`, the only module
that imports rclpy and message packages.
"""

import os
import signal
import sys
import threading
import time
from typing import Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from inverse_dynamics.mathematics.compilation import compile_kernels, report_compiles
from inverse_dynamics.mathematics.model import ConfigError, model_warnings, RobotModel
from inverse_dynamics.node.arm_step import (
    ArmDriver, check_simulation_parameters, initial_positions, NODE_NAME, Schedule,
    SIMULATION_PARAMETER_NAMES, SIMULATION_PARAMETERS)
from inverse_dynamics.node.configuration import configure, startup_values
from inverse_dynamics.node.inverse_dynamics_node import (
    diagnostic_status, publish_diagnostics, spin)
from inverse_dynamics.plant.arm import SimulatedArm
from inverse_dynamics.robot_files.params_file import (
    parameter_file_arguments, read_parameters_file)
from rcl_interfaces.msg import ParameterDescriptor
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String

# joint_states: reliable, 100 deep (the inverse_dynamics node's best-effort subscription
# connects to it). Commands: only the latest counts (a late executor skips older ones), best
# effort so that any publisher connects.
STATE_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
COMMAND_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
WRENCH_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
_SHARED_OPTIONS = ('model_source', 'base_link', 'tip_link')
_RCLError = rclpy_implementation.RCLError
# The loop thread and the executor share the GIL; a short switch interval lets the loop take
# it back within a fraction of a period (Python's default is 5 ms, five periods at 1 kHz).
SWITCH_INTERVAL = 0.0002  # [s]


def _unused(message):
    """Stand in for the callback of a subscription that no executor spins."""


class SimulateArmNode(Node):
    """Simulate the arm of a robot file in real time: efforts in, joint states out."""

    def __init__(self, *, parameter_files=(), **kwargs):
        """
        Read the parameters, build the simulated arm (or wait for robot_description), start.

        :param parameter_files: the ``--params-file`` arguments of the process, if known.
        :param kwargs: passed to :class:`rclpy.node.Node` (``context``, ``parameter_overrides``,
            ``namespace``, ``cli_args``, ...).
        :raises ConfigError: if the parameters do not describe a valid simulation.
        """
        super().__init__(NODE_NAME, **kwargs)
        files = tuple(parameter_files) + parameter_file_arguments(kwargs.get('cli_args') or ())
        self._stop = threading.Event()
        self._thread = None
        self._driver = None
        self._inputs = None
        self._lock = threading.Lock()
        try:
            self._setup(files)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, files):
        self._name = self.get_fully_qualified_name()
        self._logger = self.get_logger()
        overrides = {name: parameter.value
                     for name, parameter in self._parameter_overrides.items()}
        source = ', '.join(files) or self._name
        self._options = check_simulation_parameters(overrides, source)
        for parameter in SIMULATION_PARAMETERS:
            self.declare_parameter(parameter.name, self._options[parameter.name],
                                   ParameterDescriptor(description=parameter.description,
                                                       read_only=True),
                                   ignore_override=True)
        robot = {name: value for name, value in overrides.items()
                 if name not in SIMULATION_PARAMETER_NAMES or name in _SHARED_OPTIONS}
        startup = startup_values(robot, files, self._name)
        for note in startup.notes:
            self._logger.info(note)
        for warning in startup.warnings:
            self._logger.warning(warning)
        self._startup = startup

        self._states_publisher = self.create_publisher(JointState, 'joint_states', STATE_QOS)
        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, '/diagnostics', QoSProfile(depth=10,
                                                        reliability=ReliabilityPolicy.RELIABLE))
        # The commands are taken by the stepping thread itself, the latest one at each tick:
        # on a node of their own that no executor spins, so that 1000 callbacks a second do not
        # compete with the stepping thread for the GIL. Hidden (a leading underscore), in this
        # node's namespace; the process' remappings apply to it as well.
        self._inputs = Node(f'_{NODE_NAME}_commands', namespace=self.get_namespace(),
                            context=self.context, start_parameter_services=False)
        self._commands = [
            (self._inputs.create_subscription(Float64MultiArray, 'effort_commands', _unused,
                                              COMMAND_QOS), self._take_command),
            (self._inputs.create_subscription(JointState, 'joint_efforts', _unused,
                                              COMMAND_QOS), self._take_named_command)]
        self.create_subscription(WrenchStamped, 'external_wrench', self._on_wrench, WRENCH_QOS)
        if self._options['model_source'] == 'robot_description':
            self.create_subscription(String, 'robot_description', self._on_robot_description,
                                     LATCHED_QOS)
            self._logger.info('waiting for the URDF on robot_description')
        else:
            configuration = configure(startup.values, startup.model_names, startup.source)
            self._start(configuration.model)
        if self._options['diagnostics_period'] > 0.0:
            self.create_timer(self._options['diagnostics_period'], self._publish_diagnostics)

    # The arm ---------------------------------------------------------------------------------

    def _start(self, model: RobotModel):
        options = self._options
        # After an install only (each kernel says so): before the arm, whose checks and steps
        # call them, so that no compile stalls the stepping thread at the first command.
        report_compiles(self._logger.info)
        compile_kernels(['simulated arm', 'functions', 'one state'])
        arm = SimulatedArm(
            model, timestep=1.0 / options['rate_hz'], friction=options['friction'],
            integrator=options['integrator'],
            noise=(options['position_noise'], options['velocity_noise'],
                   options['effort_noise']),
            seed=None if options['noise_seed'] < 0 else options['noise_seed'])
        for warning in model_warnings(model) + list(arm.warnings):
            self._logger.warning(warning)
        initial = initial_positions(options['initial_positions'], model.dof, model.joint_names,
                                    self._name)
        self._driver = ArmDriver(arm, options, initial, time.monotonic())
        self._thread = threading.Thread(target=self._loop, name='simulate_arm', daemon=True)
        self._thread.start()
        self._logger.info(
            f'simulating {model.source}: {model.dof} joints ({", ".join(model.joint_names)}) '
            f'at {options["rate_hz"]:g} Hz, {options["integrator"]}, friction '
            f'{options["friction"]}; held at {initial.tolist()} until the first effort command '
            f'on {self.resolve_topic_name("effort_commands")}; publishing '
            f'{self._states_publisher.topic_name}')

    def realtime(self, thread: str) -> bool:
        """
        Give the calling thread SCHED_FIFO at ``realtime_priority``, if asked and allowed.

        The stepping thread asks for itself, :func:`main` for the executor's: the two share
        the GIL, and an executor thread that a busy machine preempts while it holds the GIL
        would stall the stepping thread however high its priority.

        :param thread: what to call the thread in the log.
        :return: whether the thread now runs with SCHED_FIFO.
        """
        priority = self._options['realtime_priority']
        if not priority:
            return False
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        except (AttributeError, OSError) as error:
            self._logger.warning(f'realtime_priority {priority}: the {thread} thread keeps '
                                 f'normal scheduling ({error}); on a busy machine it misses '
                                 'more deadlines')
            return False
        self._logger.info(f'the {thread} thread runs with SCHED_FIFO priority {priority}')
        return True

    def _loop(self):
        self.realtime('stepping')
        driver = self._driver
        period = driver.period
        period_ns = int(round(period * 1e9))
        start_ns = self.get_clock().now().nanoseconds
        message = JointState()
        message.name = list(driver.joint_names)
        schedule = Schedule(period, time.monotonic())
        publish = self._states_publisher.publish
        while not self._stop.is_set():
            wait = schedule.wait(time.monotonic())
            if wait > 0.0 and self._stop.wait(wait):
                break
            started = time.monotonic()
            self._take_commands()
            with self._lock:
                notes = driver.tick(started)
                state = driver.measurement()
                stamp = start_ns + driver.ticks * period_ns
            message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
            message.position = state.position.tolist()
            message.velocity = state.velocity.tolist()
            message.effort = state.effort.tolist()
            try:
                publish(message)
            except _RCLError:  # the context shut down under the loop
                break
            finished = time.monotonic()
            with self._lock:
                driver.deadline(started, finished, schedule.due)
                if schedule.advance(finished):
                    driver.resyncs += 1
            for level, text in notes:
                getattr(self._logger, level)(text)

    # Inputs ----------------------------------------------------------------------------------

    def _log_drop(self, what: str, result):
        dropped, note = result
        if dropped is not None:
            reason, detail = dropped
            self._logger.warning(f'dropped {what} ({reason}): {detail}',
                                 throttle_duration_sec=5.0)
        elif note is not None:
            self._logger.info(note)

    def _take_command(self, message: Float64MultiArray, now: float):
        return self._driver.take_command(message.data, now)

    def _take_named_command(self, message: JointState, now: float):
        return self._driver.take_named_command(message.name, message.effort, now)

    def _take_commands(self):
        """Take the latest effort command of each topic, if one arrived (the stepping thread)."""
        for subscription, take in self._commands:
            # What an executor does to take a message (rclpy's own _take_subscription).
            with subscription.handle:
                taken = subscription.handle.take_message(subscription.msg_type, False)
            if taken is not None:
                with self._lock:
                    result = take(taken[0], time.monotonic())
                self._log_drop(f'a {subscription.topic_name} message', result)

    def _on_wrench(self, message: WrenchStamped):
        if self._driver is None:
            return
        force, torque = message.wrench.force, message.wrench.torque
        with self._lock:
            refused = self._driver.take_wrench(message.header.frame_id,
                                               (force.x, force.y, force.z),
                                               (torque.x, torque.y, torque.z), time.monotonic())
        if refused:
            self._logger.warning(f'dropped an external_wrench message: {refused}',
                                 throttle_duration_sec=5.0)

    def _on_robot_description(self, message: String):
        if self._driver is not None:
            self._logger.warning('a new robot_description is ignored: the arm is already '
                                 'simulated (restart the node to change it)')
            return
        startup = self._startup
        try:
            configuration = configure(startup.values, startup.model_names, startup.source,
                                      description=message.data)
            self._start(configuration.model)
        except ConfigError as error:
            self._logger.error(f'robot_description refused: {error}')

    # Diagnostics -----------------------------------------------------------------------------

    @property
    def driver(self) -> Optional[ArmDriver]:
        """Return the driver of the simulated arm (None before robot_description arrived)."""
        return self._driver

    def diagnostic_status(self) -> DiagnosticStatus:
        """Return the status of the last period and the totals, and start a new period."""
        name = f'{self._name}: simulated arm'
        if self._driver is None:
            return diagnostic_status(name, 'robot_description', 2,
                                     'no robot model yet (waiting for robot_description)', ())
        with self._lock:
            level, text, values = self._driver.report(time.monotonic())
        return diagnostic_status(name, self._driver.arm.model.source, level, text, values)

    def _publish_diagnostics(self):
        publish_diagnostics(self, self._diagnostics_publisher, self.diagnostic_status())

    def destroy_node(self):
        """Stop the simulation thread, then destroy the node (and its command node)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(5.0)
        if self._inputs is not None:
            self._inputs.destroy_node()
        return super().destroy_node()


def main(args=None) -> int:
    """
    Run the simulated arm until SIGINT or SIGTERM.

    :param args: command-line arguments (default: ``sys.argv``), e.g. ``--ros-args
        --params-file config/seed_robot.yaml -p initial_positions:=[0.3,0,0,0,0,0]``.
    :return: the exit code: 0 after a clean shutdown, 1 for an invalid configuration.
    """
    arguments = sys.argv if args is None else args
    stop = threading.Event()
    previous = {number: signal.signal(number, lambda *_: stop.set())
                for number in (signal.SIGINT, signal.SIGTERM)}
    switch_interval = sys.getswitchinterval()
    sys.setswitchinterval(SWITCH_INTERVAL)
    node = None
    try:
        files = parameter_file_arguments(arguments)
        for path in files:
            read_parameters_file(path)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        node = SimulateArmNode(parameter_files=files)
        node.realtime('executor')
        spin(node, stop)
    except (ConfigError, _RCLError) as error:
        print(f'{NODE_NAME}: error: {error}', file=sys.stderr)
        return 1
    except ExternalShutdownException:
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        sys.setswitchinterval(switch_interval)
        for number, handler in previous.items():
            signal.signal(number, handler)
    return 0


if __name__ == '__main__':
    sys.exit(main())
