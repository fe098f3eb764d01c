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
Launch-free integration tests: the inverse_dynamics node in-process, over real DDS.

For tests of a system with this node in it, without launch files::

    from inverse_dynamics.testing import running_node
    from sensor_msgs.msg import JointState

    def test_my_arm_holds_still():
        with running_node(params_file='config/my_robot.yaml',
                          parameters={'acceleration_source': 'zero'}) as run:
            state = JointState(name=['joint1', 'joint2'], position=[0.3, -0.2],
                               velocity=[0.0, 0.0])
            torques, commands = run.probe.connect(state)
            assert abs(torques.effort[1] - 3.54) < 1e-2

:class:`RosContext` is a private rclpy context on its own domain with an executor spinning in a
background thread; :class:`Probe` is the test's side of the node's topics (it publishes
``joint_states`` and keeps every ``joint_torques``, ``effort_commands`` and ``/diagnostics``
message); :func:`running_node` puts the two and an
:class:`~inverse_dynamics.node.inverse_dynamics_node.InverseDynamicsNode` together and shuts
everything down cleanly. DDS stays on this machine: unless the environment says otherwise,
``ROS_AUTOMATIC_DISCOVERY_RANGE`` is set to ``LOCALHOST`` before the context starts, and the
domain id is ``ROS_DOMAIN_ID`` or one derived from the process id. With the node's subpackage
(:mod:`inverse_dynamics.node`), the only part of the package that imports rclpy.

Closed loops with the simulated arm: :func:`closed_loop` runs ``simulate_arm`` and the node as
processes (:class:`RosProcess`) in one namespace, where the node's efforts drive the arm;
:class:`JointStateRecorder` keeps the arm's joint states for the test, and an
:class:`EffortController` puts the test's own control law in the loop (see
:func:`closed_loop` for an example).
"""

from contextlib import contextmanager
import itertools
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, Dict, Mapping, Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
import numpy as np
import rclpy
from rclpy._rclpy_pybind11 import InvalidHandle
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

TIMEOUT = 10.0  # [s] for any single wait; an answer takes milliseconds
_namespaces = itertools.count()


def default_domain_id() -> int:
    """Return ``ROS_DOMAIN_ID`` if set, else a domain id in 1..100 derived from the process id."""
    value = os.environ.get('ROS_DOMAIN_ID')
    return int(value) if value else 1 + os.getpid() % 100


def unique_namespace(prefix: str = 'inverse_dynamics_test') -> str:
    """Return a ROS namespace that no other test, process or run on this machine uses."""
    return f'/{prefix}_{os.getpid()}_{next(_namespaces)}'


def wait_for(predicate, timeout: float = TIMEOUT, interval: float = 0.002):
    """
    Poll ``predicate`` until it returns something true or ``timeout`` [s] passes.

    :param predicate: a function of no arguments.
    :param timeout: the longest wait [s].
    :param interval: the polling period [s].
    :return: the last value of ``predicate()``.
    """
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value or time.monotonic() > deadline:
            return value
        time.sleep(interval)


class RosContext:
    """A private rclpy Context on one domain, with a SingleThreadedExecutor in a thread."""

    def __init__(self, domain_id: Optional[int] = None):
        """
        Start the context and its executor thread.

        :param domain_id: the DDS domain (default: :func:`default_domain_id`).
        """
        os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        self.domain_id = default_domain_id() if domain_id is None else domain_id
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.executor = SingleThreadedExecutor(context=self.context)
        self._closing = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        # As Executor.spin(), but a node destroyed while the executor waits on its entities or
        # runs one of its callbacks (remove() from the test's thread) does not end the thread:
        # that wait or callback meets InvalidHandle, and the next wait no longer has the node.
        while self.context.ok() and not self._closing.is_set():
            try:
                self.executor.spin_once()
            except InvalidHandle:
                continue
            except ExternalShutdownException:
                return

    def add(self, node: Node) -> Node:
        """Spin ``node`` with this context's executor; return it."""
        self.executor.add_node(node)
        return node

    def remove(self, node: Node):
        """Stop spinning ``node`` and destroy it."""
        self.executor.remove_node(node)
        node.destroy_node()

    def close(self):
        """Stop the executor and shut the context down."""
        self._closing.set()
        self.executor.shutdown(timeout_sec=TIMEOUT)
        self._thread.join(TIMEOUT)
        self.context.try_shutdown()


class Probe:
    """
    The test's side of the node's topics: publishes inputs, records every output.

    It publishes ``joint_states``, ``joint_trajectory`` and ``tip_wrench``, and keeps the
    ``joint_torques``, ``effort_commands``, ``joint_trajectory_with_effort`` and
    ``/diagnostics`` messages it receives (in :attr:`torques`, :attr:`commands`,
    :attr:`trajectories`, :attr:`diagnostics`).
    """

    def __init__(self, ros: RosContext, namespace: str = '', reliable_input: bool = True,
                 node: Optional[Node] = None):
        """
        Create the probe node in ``namespace`` and spin it with ``ros``.

        :param ros: the context to live in.
        :param namespace: the namespace of the node under test ('' for none).
        :param reliable_input: publish joint_states reliably (false: the sensor-data profile).
        :param node: the node under test when it runs in this process: :meth:`connect` then
            reads its counters to say why it did not answer (else its ``/diagnostics``).
        """
        self._ros = ros
        self._namespace = namespace.rstrip('/')
        self._node_under_test = node
        self.node = Node('probe', namespace=namespace or None, context=ros.context,
                         start_parameter_services=False)
        self.lock = threading.Condition()
        self.torques = []
        self.commands = []
        self.trajectories = []
        self.diagnostics = []
        reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        self.publisher = self.node.create_publisher(
            JointState, 'joint_states', reliable if reliable_input else qos_profile_sensor_data)
        self.trajectory_publisher = self.node.create_publisher(
            JointTrajectory, 'joint_trajectory', QoSProfile(
                depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.wrench_publisher = self.node.create_publisher(WrenchStamped, 'tip_wrench', QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE))
        self._answers = self.node.create_subscription(
            JointTrajectory, 'joint_trajectory_with_effort', self._keep(self.trajectories),
            reliable)
        self.node.create_subscription(JointState, 'joint_torques', self._keep(self.torques),
                                      reliable)
        self.node.create_subscription(Float64MultiArray, 'effort_commands',
                                      self._keep(self.commands), reliable)
        self.node.create_subscription(DiagnosticArray, '/diagnostics',
                                      self._keep(self.diagnostics), reliable)
        ros.add(self.node)

    def _keep(self, store):
        def callback(message):
            with self.lock:
                store.append(message)
                self.lock.notify_all()
        return callback

    def counts(self):
        """Return how many joint_torques and effort_commands messages arrived so far."""
        with self.lock:
            return len(self.torques), len(self.commands)

    def exchange(self, message: JointState, timeout: float = TIMEOUT):
        """
        Publish one JointState and return the node's answer.

        :param message: the JointState to send.
        :param timeout: the longest wait [s].
        :return: (joint_torques, effort_commands) messages answering it.
        :raises AssertionError: if no answer arrives in time (saying why, as :meth:`connect`).
        """
        torques, commands = self.counts()
        before = self._node_counts()
        self.publisher.publish(message)
        with self.lock:
            answered = self.lock.wait_for(
                lambda: len(self.torques) > torques and len(self.commands) > commands, timeout)
            if answered:
                return self.torques[-1], self.commands[-1]
        raise AssertionError(f'no answer from the node within the timeout: '
                             f'{self._why_unanswered(1, before)}')

    def exchange_trajectory(self, message: JointTrajectory, timeout: float = TIMEOUT):
        """
        Publish one JointTrajectory and return the node's answer, the same with its efforts.

        :param message: the trajectory to send.
        :param timeout: the longest wait [s].
        :return: the ``joint_trajectory_with_effort`` message answering it.
        :raises AssertionError: if no answer arrives in time.
        """
        assert wait_for(lambda: self.trajectory_publisher.get_subscription_count() > 0
                        and self.node.count_publishers(self._answers.topic_name) > 0,
                        timeout), 'the node is not on the trajectory topics'
        with self.lock:
            count = len(self.trajectories)
        self.trajectory_publisher.publish(message)
        with self.lock:
            answered = self.lock.wait_for(lambda: len(self.trajectories) > count, timeout)
            assert answered, 'no trajectory answer from the node within the timeout'
            return self.trajectories[-1]

    def connect(self, message: JointState, timeout: float = TIMEOUT):
        """
        Resend ``message`` until the node answers (discovery done); return the answer.

        :param message: a JointState the node accepts; resending it must not change its state.
        :param timeout: the longest wait [s].
        :return: (joint_torques, effort_commands).
        :raises AssertionError: if the node never answers, saying why when the node's counters
            (or its ``/diagnostics``) tell: e.g. that it dropped every message, and the reason.
        """
        deadline = time.monotonic() + timeout
        assert wait_for(lambda: self.publisher.get_subscription_count() > 0, timeout), \
            'the node never subscribed to joint_states'
        before = self._node_counts()
        sent = 0
        while time.monotonic() < deadline:
            torques, commands = self.counts()
            self.publisher.publish(message)
            sent += 1
            with self.lock:
                if self.lock.wait_for(lambda: len(self.torques) > torques
                                      and len(self.commands) > commands, 0.2):
                    break
        else:
            raise AssertionError(f'the node never answered: {self._why_unanswered(sent, before)}')
        # Answers to earlier resends may still be on their way: let them land now, so that
        # exchange() cannot take one of them for the answer to its own message.
        settled = self.counts()
        while time.monotonic() < deadline:
            time.sleep(0.25)
            if self.counts() == settled:
                break
            settled = self.counts()
        with self.lock:
            return self.torques[-1], self.commands[-1]

    def _node_counts(self):
        """Return the node's (received, dropped) totals, or None when it is not in process."""
        node = self._node_under_test
        if node is None:
            return None
        statistics = node.statistics
        return statistics.received, sum(statistics.drops.values())

    def _why_unanswered(self, sent: int, before) -> str:
        """Return what the node's counters (or its latest diagnostics) say about the silence."""
        node = self._node_under_test
        if node is not None:
            received, dropped = (now - then for now, then in zip(self._node_counts(), before))
            last = node.statistics.last_drop
            if not received:
                return (f'it received none of the {sent} joint_states messages sent (another '
                        'topic, namespace or domain?)')
            if dropped == received and last is not None:
                return f'it dropped every message ({last[0]}): {last[1]}'
            if not node.configuration.options['enabled']:
                return f'it received {received} messages but publishes nothing: enabled is false'
            return f'it received {received} messages and dropped {dropped}'
        with self.lock:
            statuses = [status for array in self.diagnostics for status in array.status
                        if status.name.startswith(f'{self._namespace}/')
                        and status.name.endswith(': inverse dynamics')]
        if not statuses:
            return (f'{sent} joint_states messages sent, and no /diagnostics from a node in '
                    f'{self._namespace or "/"} to say why')
        values = {item.key: item.value for item in statuses[-1].values}
        text = (f'its /diagnostics: messages_received {values.get("messages_received")}, '
                f'messages_published {values.get("messages_published")}, last_drop '
                f'{values.get("last_drop")}')
        warnings = [status for status in statuses if status.level != DiagnosticStatus.OK]
        return text + (f'; its latest warning: {warnings[-1].message}' if warnings else '')

    def destroy(self):
        """Remove the probe node from its context."""
        self._ros.remove(self.node)


class RunningNode:
    """What :func:`running_node` yields: the node, its probe, and their context."""

    def __init__(self, ros: RosContext, node: Node, probe: Probe):
        """Hold the parts (see :func:`running_node`)."""
        self.ros = ros
        self.node = node
        self.probe = probe


def start_node(ros: RosContext, parameters: Optional[Mapping[str, Any]] = None,
               namespace: Optional[str] = None, params_file: Optional[str] = None, **kwargs):
    """
    Start an InverseDynamicsNode spun by ``ros``.

    :param ros: the context.
    :param parameters: flat parameter values (``{'joint2.mass': 3.0}``) given to the node as
        overrides, on top of ``params_file``.
    :param namespace: the node's namespace (default: :func:`unique_namespace`).
    :param params_file: a parameter file, read as ``--params-file`` would be.
    :param kwargs: further keyword arguments of the node (``cli_args``, ...).
    :return: the node.
    """
    from inverse_dynamics.node.inverse_dynamics_node import InverseDynamicsNode

    overrides = [Parameter(name, value=value) for name, value in (parameters or {}).items()]
    if params_file is not None:
        kwargs['cli_args'] = ['--ros-args', '--params-file', os.fspath(params_file),
                              *(kwargs.get('cli_args') or ())]
    node = InverseDynamicsNode(context=ros.context, namespace=namespace or unique_namespace(),
                               parameter_overrides=overrides, **kwargs)
    return ros.add(node)


@contextmanager
def running_node(parameters: Optional[Mapping[str, Any]] = None, *,
                 params_file: Optional[str] = None, domain_id: Optional[int] = None,
                 reliable_input: bool = True, **kwargs):
    """
    Run the node and a probe on a private context until the ``with`` block ends.

    :param parameters: flat parameter values for the node (overrides).
    :param params_file: a parameter file for the node (``--params-file``).
    :param domain_id: the DDS domain (default: :func:`default_domain_id`).
    :param reliable_input: whether the probe publishes joint_states reliably.
    :param kwargs: further keyword arguments of the node (``namespace``, ``cli_args``, ...).
    :return: a context manager yielding a :class:`RunningNode`.
    """
    ros = RosContext(domain_id)
    node = probe = None
    try:
        node = start_node(ros, parameters, params_file=params_file, **kwargs)
        probe = Probe(ros, node.get_namespace().rstrip('/'), reliable_input, node=node)
        yield RunningNode(ros, node, probe)
    finally:
        if probe is not None:
            probe.destroy()
        if node is not None:
            ros.remove(node)
        ros.close()


# Closed loops: the package's programs as processes, the arm's joint states, a controller ------

PROGRAMS = {
    'inverse_dynamics_node': 'inverse_dynamics.node.inverse_dynamics_node',
    'simulate_arm': 'inverse_dynamics.node.simulate_arm_node',
}


def parameter_arguments(parameters: Optional[Mapping[str, Any]]) -> list:
    """
    Return ``-p name:=value`` ROS arguments for flat parameter values.

    :param parameters: name -> bool, number, string or list of numbers.
    :return: the arguments, in order.
    """
    arguments = []
    for name, value in (parameters or {}).items():
        if isinstance(value, bool):
            text = 'true' if value else 'false'
        elif isinstance(value, (list, tuple)):
            text = '[' + ','.join(repr(float(item)) for item in value) + ']'
        elif isinstance(value, float):
            text = repr(value)
        else:
            text = str(value)
        arguments += ['-p', f'{name}:={text}']
    return arguments


class RosProcess:
    """
    One of this package's ROS 2 programs in a subprocess, in a namespace, its output in a file.

    DDS stays on this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless the
    environment says otherwise) on the domain of :func:`default_domain_id`.
    """

    def __init__(self, program: str, *ros_arguments, namespace: Optional[str] = None,
                 domain_id: Optional[int] = None):
        """
        Start ``program`` (``simulate_arm`` or ``inverse_dynamics_node``).

        :param program: one of :data:`PROGRAMS`.
        :param ros_arguments: what follows ``--ros-args`` (``--params-file F``, ``-p x:=1``).
        :param namespace: its namespace (default: :func:`unique_namespace`).
        :param domain_id: the DDS domain (default: :func:`default_domain_id`).
        """
        if program not in PROGRAMS:
            raise ValueError(f'program: must be one of {", ".join(PROGRAMS)}, got {program!r}')
        self.program = program
        self.namespace = namespace or unique_namespace(program)
        environment = dict(os.environ)
        environment.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        environment['ROS_DOMAIN_ID'] = str(default_domain_id() if domain_id is None
                                           else domain_id)
        environment['PYTHONUNBUFFERED'] = '1'
        self._log = tempfile.TemporaryFile('w+')
        self.process = subprocess.Popen(
            [sys.executable, '-m', PROGRAMS[program], '--ros-args', '-r',
             f'__ns:={self.namespace}', *ros_arguments],
            stdout=self._log, stderr=subprocess.STDOUT, env=environment, text=True)

    @property
    def output(self) -> str:
        """Return what the program printed so far (stdout and stderr)."""
        self._log.flush()
        self._log.seek(0)
        return self._log.read()

    def stop(self, timeout: float = TIMEOUT) -> int:
        """Stop the program with SIGINT (SIGKILL after ``timeout`` [s]); return its exit code."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout)
        return self.process.returncode


class JointStateRecorder:
    """Keep the ``joint_states`` of a namespace: stamps, positions, velocities, efforts."""

    def __init__(self, ros: RosContext, namespace: str = '', topic: str = 'joint_states'):
        """
        Subscribe (reliable, 1000 deep) in ``namespace`` with ``ros``.

        :param ros: the context to live in.
        :param namespace: the namespace of the publisher ('' for none).
        :param topic: the topic, relative to the namespace.
        """
        self._ros = ros
        self.node = Node('joint_state_recorder', namespace=namespace or None,
                         context=ros.context, start_parameter_services=False)
        self.lock = threading.Condition()
        self._rows = []
        self.node.create_subscription(JointState, topic, self._keep, QoSProfile(
            depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        ros.add(self.node)

    def _keep(self, message: JointState):
        stamp = message.header.stamp
        row = (stamp.sec * 1_000_000_000 + stamp.nanosec, tuple(message.position),
               tuple(message.velocity), tuple(message.effort))
        with self.lock:
            self._rows.append(row)
            self.lock.notify_all()

    def __len__(self) -> int:
        """Return how many messages arrived."""
        with self.lock:
            return len(self._rows)

    def wait_for(self, predicate, timeout: float = TIMEOUT) -> bool:
        """Wait until ``predicate(recorder)`` is true; return whether it became true in time."""
        with self.lock:
            return self.lock.wait_for(lambda: predicate(self), timeout)

    def wait_released(self, timeout: float = TIMEOUT) -> int:
        """
        Wait for the first message with a non-zero effort (simulate_arm's brakes released).

        :return: its index.
        :raises AssertionError: if none arrives in time.
        """
        def released(recorder):
            return recorder._first_effort() is not None
        assert self.wait_for(released, timeout), 'the arm was never driven (no non-zero effort)'
        return self._first_effort()

    def _first_effort(self) -> Optional[int]:
        for index, (_, _, _, effort) in enumerate(self._rows):
            if any(effort):
                return index
        return None

    def wait_seconds(self, start: int, seconds: float, timeout: float = TIMEOUT) -> bool:
        """Wait until the stamps reach ``seconds`` [s] past message ``start``'s."""
        with self.lock:
            first = self._rows[start][0]
        return self.wait_for(lambda recorder: recorder._rows[-1][0] - first
                             >= seconds * 1e9, timeout + seconds)

    def samples(self, start: int = 0, seconds: Optional[float] = None) -> Dict[str, np.ndarray]:
        """
        Return the messages from index ``start`` on as arrays.

        :param start: the first message.
        :param seconds: keep only those within this time [s] of the first one (None: all).
        :return: ``stamp`` [ns] of each header, ``time`` [s] since the first one, and
            ``position``, ``velocity``, ``effort`` of shape (messages, joints).
        """
        with self.lock:
            rows = self._rows[start:]
        stamps = np.array([row[0] for row in rows], dtype=np.int64)
        time_s = (stamps - stamps[0]) * 1e-9 if len(rows) else np.zeros(0)
        keep = slice(None) if seconds is None else time_s <= seconds + 1e-12
        return {'stamp': stamps[keep], 'time': time_s[keep],
                'position': np.array([row[1] for row in rows])[keep],
                'velocity': np.array([row[2] for row in rows])[keep],
                'effort': np.array([row[3] for row in rows])[keep]}

    def destroy(self):
        """Remove the recorder from its context."""
        self._ros.remove(self.node)


class EffortController:
    """
    A controller under test: for each ``joint_states`` it publishes ``effort_commands``.

    The law gets the time [s] since the first joint state it saw (from the header stamps,
    :attr:`start_stamp` [ns]) and the measured positions and velocities in the message's order,
    and returns the efforts in model order, or None to publish nothing.
    """

    def __init__(self, ros: RosContext, namespace: str, law):
        """
        Subscribe to ``joint_states`` and publish ``effort_commands`` in ``namespace``.

        :param ros: the context to live in.
        :param namespace: the namespace of the arm.
        :param law: a function ``(time, position, velocity) -> efforts or None``.
        """
        self._ros = ros
        self._law = law
        self._lock = threading.Lock()
        self._closed = False
        self.start_stamp = None
        self.errors = []
        self.node = Node('effort_controller', namespace=namespace or None, context=ros.context,
                         start_parameter_services=False)
        self.publisher = self.node.create_publisher(Float64MultiArray, 'effort_commands', 10)
        # Only the latest state counts: a controller that fell behind skips the older ones.
        self.node.create_subscription(JointState, 'joint_states', self._on_state, QoSProfile(
            depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        ros.add(self.node)

    def _on_state(self, message: JointState):
        stamp = message.header.stamp
        now = stamp.sec * 1_000_000_000 + stamp.nanosec
        if self.start_stamp is None:
            self.start_stamp = now
        try:
            efforts = self._law((now - self.start_stamp) * 1e-9, np.array(message.position),
                                np.array(message.velocity))
        except Exception as error:  # noqa: B902 - kept for the test to see
            self.errors.append(error)
            return
        if efforts is None:
            return
        command = Float64MultiArray(data=[float(value) for value in efforts])
        with self._lock:  # not after destroy() began
            if not self._closed:
                self.publisher.publish(command)

    def destroy(self):
        """Stop publishing and remove the controller from its context."""
        with self._lock:
            self._closed = True
        self._ros.remove(self.node)


class ClosedLoop:
    """What :func:`closed_loop` yields: the context, the processes and the joint states."""

    def __init__(self, ros: RosContext, namespace: str, arm: RosProcess,
                 node: Optional[RosProcess], states: JointStateRecorder):
        """Hold the parts (see :func:`closed_loop`)."""
        self.ros = ros
        self.namespace = namespace
        self.arm = arm
        self.node = node
        self.states = states


@contextmanager
def closed_loop(params_file=None, arm_parameters: Optional[Mapping[str, Any]] = None,
                node_parameters: Optional[Mapping[str, Any]] = None, *, node: bool = True,
                node_arguments=(), domain_id: Optional[int] = None):
    """
    Run ``simulate_arm`` and the inverse_dynamics node as processes closing a loop over DDS.

    Both get ``params_file`` and live in one fresh namespace, where the node's
    ``effort_commands`` drive the arm and the arm's ``joint_states`` feed the node. The test
    sees the joint states through a :class:`JointStateRecorder`::

        from inverse_dynamics.testing import closed_loop
        import numpy as np

        def test_gravity_compensation_holds_my_arm():
            q0 = [0.3, -0.5, 0.1, 0.4, -0.2, 0.7]
            with closed_loop('config/seed_robot.yaml',
                             arm_parameters={'initial_positions': q0}) as loop:
                start = loop.states.wait_released()
                assert loop.states.wait_seconds(start, 5.0)
                positions = loop.states.samples(start, seconds=5.0)['position']
            assert np.abs(positions - q0).max() < 1e-3

    :param params_file: the robot file of both (None: the default robot).
    :param arm_parameters: simulate_arm's parameters (``initial_positions``, noise, ...).
    :param node_parameters: the node's parameters.
    :param node: start the node (false: the test drives the arm, e.g. with an
        :class:`EffortController`).
    :param node_arguments: further ROS arguments of the node (remappings).
    :param domain_id: the DDS domain (default: :func:`default_domain_id`).
    :return: a context manager yielding a :class:`ClosedLoop`.
    """
    files = [] if params_file is None else ['--params-file', os.fspath(params_file)]
    ros = RosContext(domain_id)
    namespace = unique_namespace('closed_loop')
    started = []
    states = None
    try:
        states = JointStateRecorder(ros, namespace)
        arm = RosProcess('simulate_arm', *files, *parameter_arguments(arm_parameters),
                         namespace=namespace, domain_id=ros.domain_id)
        started.append(arm)
        inverse = None
        if node:
            inverse = RosProcess('inverse_dynamics_node', *files,
                                 *parameter_arguments(node_parameters), *node_arguments,
                                 namespace=namespace, domain_id=ros.domain_id)
            started.append(inverse)
        yield ClosedLoop(ros, namespace, arm, inverse, states)
    finally:
        for process in reversed(started):
            process.stop()
        if states is not None:
            states.destroy()
        ros.close()
