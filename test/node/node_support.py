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

"""Messages, checks and processes shared by the node tests (the seed robot's JointStates)."""

import os
from pathlib import Path
import subprocess
import threading

from inverse_dynamics import load_model, load_parameters_file
from inverse_dynamics.testing import unique_namespace
import numpy as np
from seed_case import Q, QD, SEED_FILE
from support import console_script

START_TIMEOUT = 30.0  # [s] process start-up on a busy machine (a normal start takes ~1 s)
NODE_TOPICS = ('joint_states', 'joint_torques', 'effort_commands', 'joint_trajectory',
               'joint_trajectory_with_effort', 'tip_wrench', 'payload')
SEED = load_parameters_file(SEED_FILE)
SEED_MODEL = load_model(SEED_FILE)
JOINTS = SEED_MODEL.joint_names
# Input order: shuffled, with joints that are not in the model.
SHUFFLED = ('gripper_finger', 'joint4', 'joint1', 'joint6', 'camera_pan', 'joint3', 'joint5',
            'joint2')


def joint_state(q=Q, qd=QD, stamp_ns=1_000_000_000, order=SHUFFLED, extra=(0.25, -1.5),
                frame_id='base', joints=JOINTS):
    """Return a JointState of model-order ``q``, ``qd`` sent in ``order`` (None: no velocity)."""
    from sensor_msgs.msg import JointState

    message = JointState()
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(int(stamp_ns), 10**9)
    message.header.frame_id = frame_id
    extras = iter(extra * len(order))
    values = {name: (float(q[i]), None if qd is None else float(qd[i]))
              for i, name in enumerate(joints)}
    message.name = list(order)
    message.position = [values[name][0] if name in values else next(extras) for name in order]
    if qd is not None:
        message.velocity = [values[name][1] if name in values else 0.5 for name in order]
    return message


def seed_parameters(**changes):
    """Return the seed robot's flat parameters with ``changes`` applied."""
    parameters = dict(SEED)
    parameters.update(changes)
    return parameters


def assert_answer(answer, expected, q=Q, qd=QD, stamp_ns=None, tolerance=1e-9, command=None):
    """
    Check a (joint_torques, effort_commands) answer: efforts, state used, names, stamp.

    ``command`` is the expected effort_commands when they differ from the efforts: without
    M qdd of a differentiated qdd, by default (None: equal to ``expected``).
    """
    torques, commands = answer
    assert tuple(torques.name) == JOINTS
    np.testing.assert_allclose(torques.effort, expected, rtol=0, atol=tolerance)
    np.testing.assert_allclose(commands.data, expected if command is None else command, rtol=0,
                               atol=tolerance)
    np.testing.assert_allclose(torques.position, q, rtol=0, atol=0)
    np.testing.assert_allclose(torques.velocity, qd, rtol=0, atol=0)
    if stamp_ns is not None:
        stamp = torques.header.stamp
        assert stamp.sec * 10**9 + stamp.nanosec == stamp_ns


class NodeProcess:
    """
    ``inverse_dynamics_node`` in a subprocess, its output in files.

    Its topics are remapped into a namespace of this test alone; the node keeps its name and
    namespace (the shipped files' ``/**`` key would reach it anyway).
    """

    def __init__(self, tmp_path: Path, *ros_arguments: str):
        self.namespace = unique_namespace()
        self.stdout_path = tmp_path / 'stdout.txt'
        self.stderr_path = tmp_path / 'stderr.txt'
        remaps = []
        for topic in NODE_TOPICS:
            remaps += ['-r', f'{topic}:={self.namespace}/{topic}']
        command = [console_script('inverse_dynamics_node'), '--ros-args', *remaps, *ros_arguments]
        with open(self.stdout_path, 'wb') as stdout, open(self.stderr_path, 'wb') as stderr:
            # The environment carries ROS_AUTOMATIC_DISCOVERY_RANGE and ROS_DOMAIN_ID
            # (node/conftest.py).
            self.process = subprocess.Popen(command, stdout=stdout, stderr=stderr,
                                            env=dict(os.environ))

    def wait(self, timeout: float = START_TIMEOUT) -> int:
        return self.process.wait(timeout)

    @property
    def output(self) -> str:
        return (self.stdout_path.read_text(errors='replace')
                + self.stderr_path.read_text(errors='replace'))

    def stop(self):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(START_TIMEOUT)


class RosoutLines:
    """The /rosout lines of one node, as they arrive."""

    def __init__(self, probe, node):
        from rcl_interfaces.msg import Log
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        self.name = node.get_logger().name
        self.lock = threading.Lock()
        self.lines = []
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        probe.node.create_subscription(Log, '/rosout', self._keep, qos)

    def _keep(self, message):
        if message.name == self.name:
            with self.lock:
                self.lines.append((message.level, message.msg))

    def containing(self, text):
        with self.lock:
            return [line for line in self.lines if text in line[1]]
