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
Shared fixtures of the node tests: a private rclpy Context, a spinning executor and a probe.

DDS discovery stays on this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, set here for
this process and every subprocess it starts) on the domain ``ROS_DOMAIN_ID`` (``make test``
sets it; otherwise one in 11..19). Every test node lives in a namespace of its own (process id
and a counter), so parallel test runs on one domain never see each other's topics.
"""

import faulthandler
import itertools
import os
from pathlib import Path
import shutil
import sys
import threading
import time

import pytest

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
if not os.environ.get('ROS_DOMAIN_ID'):
    os.environ['ROS_DOMAIN_ID'] = str(11 + os.getpid() % 9)
DOMAIN_ID = int(os.environ['ROS_DOMAIN_ID'])
TIMEOUT = 10.0  # [s] for any single wait; a pass takes milliseconds
WATCHDOG = 150.0  # [s] for one whole test: beyond it the run stops with every thread's stack

_namespaces = itertools.count()


def pytest_configure(config):
    config.addinivalue_line('markers', 'dds: talks over DDS (runs under the watchdog)')


def console_script(name: str) -> str:
    """Return the installed console script ``name``: next to this interpreter, or on PATH."""
    found = shutil.which(name, path=str(Path(sys.executable).parent)) or shutil.which(name)
    assert found, f'{name} is not installed'
    return found


def unique_namespace() -> str:
    """Return a ROS namespace that no other test, process or run uses."""
    return f'/inverse_dynamics_test_{os.getpid()}_{next(_namespaces)}'


def wait_for(predicate, timeout: float = TIMEOUT, interval: float = 0.002) -> bool:
    """
    Poll ``predicate`` until it returns true or ``timeout`` [s] passes.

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


class Probe:
    """The test's side of the topics: publishes joint_states, records the node's outputs."""

    def __init__(self, ros, namespace: str, reliable_input: bool = True):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node
        from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray

        self.node = Node('probe', namespace=namespace, context=ros.context,
                         start_parameter_services=False)
        self.lock = threading.Condition()
        self.torques = []
        self.commands = []
        self.diagnostics = []
        reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        self.publisher = self.node.create_publisher(
            JointState, 'joint_states', reliable if reliable_input else qos_profile_sensor_data)
        self.node.create_subscription(JointState, 'joint_torques', self._keep(self.torques),
                                      reliable)
        self.node.create_subscription(Float64MultiArray, 'effort_commands',
                                      self._keep(self.commands), reliable)
        self.node.create_subscription(DiagnosticArray, '/diagnostics',
                                      self._keep(self.diagnostics), reliable)
        ros.executor.add_node(self.node)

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

    def exchange(self, message, timeout: float = TIMEOUT):
        """
        Publish one JointState and return the node's answer.

        :param message: the JointState to send.
        :param timeout: the longest wait [s].
        :return: (joint_torques, effort_commands) messages answering it.
        """
        torques, commands = self.counts()
        self.publisher.publish(message)
        with self.lock:
            answered = self.lock.wait_for(
                lambda: len(self.torques) > torques and len(self.commands) > commands, timeout)
            assert answered, 'no answer from the node within the timeout'
            return self.torques[-1], self.commands[-1]

    def connect(self, message, timeout: float = TIMEOUT):
        """
        Resend ``message`` until the node answers (discovery done); return the answer.

        :param message: a JointState the node accepts; resending it must not change its state.
        :param timeout: the longest wait [s].
        :return: (joint_torques, effort_commands).
        """
        deadline = time.monotonic() + timeout
        assert wait_for(lambda: self.publisher.get_subscription_count() > 0, timeout), \
            'the node never subscribed to joint_states'
        while time.monotonic() < deadline:
            torques, commands = self.counts()
            self.publisher.publish(message)
            with self.lock:
                if self.lock.wait_for(lambda: len(self.torques) > torques
                                      and len(self.commands) > commands, 0.2):
                    break
        else:
            raise AssertionError('the node never answered')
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

    def destroy(self, ros):
        ros.executor.remove_node(self.node)
        self.node.destroy_node()


class Ros:
    """A private rclpy Context with a SingleThreadedExecutor spinning in a background thread."""

    def __init__(self):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.context = Context()
        rclpy.init(context=self.context, domain_id=DOMAIN_ID)
        self.executor = SingleThreadedExecutor(context=self.context)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        from rclpy.executors import ExternalShutdownException
        try:
            self.executor.spin()
        except ExternalShutdownException:
            pass

    def close(self):
        self.executor.shutdown(timeout_sec=TIMEOUT)
        self._thread.join(TIMEOUT)
        self.context.try_shutdown()


@pytest.fixture(autouse=True)
def watchdog(request):
    """Stop the run with all stacks if a DDS test hangs (a blocked middleware call, say)."""
    if not request.node.get_closest_marker('dds'):
        yield
        return
    faulthandler.dump_traceback_later(WATCHDOG, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


@pytest.fixture(scope='module')
def ros():
    """Yield a :class:`Ros` shared by one test module."""
    instance = Ros()
    yield instance
    instance.close()


@pytest.fixture
def make_node(ros):
    """
    Yield a factory that starts an InverseDynamicsNode and its Probe in a fresh namespace.

    The factory takes the node's flat parameters (a dict), ``reliable_input`` (the probe's
    joint_states QoS) and keyword arguments for the node; it returns (node, probe).
    """
    from inverse_dynamics.node import InverseDynamicsNode
    from rclpy.parameter import Parameter

    created = []

    def factory(parameters=None, reliable_input=True, **kwargs):
        namespace = unique_namespace()
        overrides = [Parameter(name, value=value) for name, value in (parameters or {}).items()]
        node = InverseDynamicsNode(context=ros.context, namespace=namespace,
                                   parameter_overrides=overrides, **kwargs)
        ros.executor.add_node(node)
        probe = Probe(ros, namespace, reliable_input)
        created.append((node, probe))
        return node, probe

    yield factory
    for node, probe in created:
        probe.destroy(ros)
        ros.executor.remove_node(node)
        node.destroy_node()
