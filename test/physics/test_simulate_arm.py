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
The simulate_arm program over DDS: brakes, commands, timeout, pushes, noise, bad parameters.

Commands by position and by name, robot_description mode and the diagnostics too. Each test
starts the program's module as a process of its own (:class:`~inverse_dynamics.testing.
RosProcess`) and talks to it from the test's context.
"""

from pathlib import Path
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from inverse_dynamics import inverse_dynamics, load_model
from inverse_dynamics.testing import (
    closed_loop, JointStateRecorder, RosContext, RosProcess, wait_for)
import numpy as np
import pytest
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from support import CONFIG

pytest.importorskip('mujoco')

pytestmark = pytest.mark.dds
START_TIMEOUT = 60.0  # [s] MuJoCo, numba's cache and DDS discovery on a busy machine
MODEL = load_model(CONFIG / 'seed_robot.yaml')
Q0 = [0.3, -0.5, 0.1, 0.4, -0.2, 0.7]
HOLD = inverse_dynamics(MODEL, np.array(Q0), np.zeros(6), np.zeros(6))
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture(scope='module')
def ros():
    context = RosContext()
    yield context
    context.close()


class Talker:
    """The test's publishers and a /diagnostics listener in the arm's namespace."""

    def __init__(self, ros, namespace):
        self.ros = ros
        self.node = Node('talker', namespace=namespace, context=ros.context)
        self.commands = self.node.create_publisher(Float64MultiArray, 'effort_commands',
                                                   RELIABLE)
        self.named = self.node.create_publisher(JointState, 'joint_efforts', RELIABLE)
        self.wrench = self.node.create_publisher(WrenchStamped, 'external_wrench', RELIABLE)
        self.description = self.node.create_publisher(String, 'robot_description', QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self.diagnostics = []
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append,
                                      RELIABLE)
        ros.add(self.node)

    def status(self, namespace, timeout=START_TIMEOUT):
        """Return the values of the latest simulated-arm status of ``namespace``."""
        def latest():
            for message in reversed(self.diagnostics):
                for status in message.status:
                    if status.name == f'{namespace}/simulate_arm: simulated arm':
                        return status
            return None
        assert wait_for(latest, timeout), 'no diagnostics from simulate_arm'
        status = latest()
        return status.message, {value.key: value.value for value in status.values}

    def destroy(self):
        self.ros.remove(self.node)


@pytest.fixture
def arm(ros):
    """Yield a factory: start simulate_arm with ROS arguments; (process, recorder, talker)."""
    started = []

    def start(*arguments):
        process = RosProcess('simulate_arm', *arguments, domain_id=ros.domain_id)
        recorder = JointStateRecorder(ros, process.namespace)
        talker = Talker(ros, process.namespace)
        started.append((process, recorder, talker))
        assert recorder.wait_for(lambda states: len(states) > 100, START_TIMEOUT), \
            process.output
        return process, recorder, talker

    yield start
    for process, recorder, talker in started:
        process.stop()
        recorder.destroy()
        talker.destroy()


def test_held_then_driven_by_name_then_zero_effort_after_the_timeout(arm):
    process, states, talker = arm('-p', f'initial_positions:={Q0}', '-p',
                                  'command_timeout:=0.3', '-p', 'diagnostics_period:=0.2')
    held = states.samples()
    np.testing.assert_array_equal(held['position'], np.tile(Q0, (len(held['position']), 1)))
    assert not held['velocity'].any() and not held['effort'].any()
    assert np.diff(held['stamp']).min() == 1_000_000  # one state per simulated millisecond
    names = list(reversed(MODEL.joint_names)) + ['gripper']
    talker.named.publish(JointState(name=names, effort=list(reversed(HOLD.tolist())) + [5.0]))
    start = states.wait_released()
    np.testing.assert_allclose(states.samples(start)['effort'][0], HOLD, atol=1e-12)
    # One command, then none: after 0.3 s the arm gets zero effort and falls.
    assert states.wait_for(lambda recorder: not any(recorder.samples(start)['effort'][-1]),
                           START_TIMEOUT)
    after = states.samples(start)
    zero = int(np.flatnonzero(~after['effort'].any(axis=1))[0])
    assert after['time'][zero] == pytest.approx(0.3, abs=0.05)
    np.testing.assert_allclose(after['position'][zero - 1], Q0, atol=1e-6)  # held until then
    assert wait_for(lambda: 'command_timeout' in process.output, START_TIMEOUT)
    assert 'no effort command for 0.3 s (command_timeout): zero effort' in process.output
    message, values = talker.status(process.namespace)
    assert wait_for(lambda: talker.status(process.namespace)[1]['commands.timeouts'] == '1')
    assert 'deadline_miss_ratio' in values and values['friction'] == 'model'


def test_bad_commands_are_dropped_and_counted_and_the_arm_keeps_running(arm):
    process, states, talker = arm('-p', 'diagnostics_period:=0.2')
    talker.commands.publish(Float64MultiArray(data=[1.0, 2.0]))
    talker.named.publish(JointState(name=['joint1'], effort=[1.0]))
    assert wait_for(lambda: talker.status(process.namespace)[1][
        'commands.dropped.length_mismatch'] == '1', START_TIMEOUT)
    assert wait_for(lambda: talker.status(process.namespace)[1][
        'commands.dropped.missing_joint'] == '1', START_TIMEOUT)
    count = len(states)
    assert states.wait_for(lambda recorder: len(recorder) > count + 100)
    assert states.samples()['effort'].any() == False  # noqa: E712 - still held, not driven
    assert f'dropped a {process.namespace}/effort_commands message (length_mismatch): 2 ' \
        'efforts for the 6 joints' in process.output


def test_noise_per_field_with_a_seed(arm):
    process, states, _ = arm('-p', f'initial_positions:={Q0}', '-p', 'position_noise:=0.001',
                             '-p', 'velocity_noise:=0.01', '-p', 'noise_seed:=3')
    assert states.wait_for(lambda recorder: len(recorder) > 2000, START_TIMEOUT)
    samples = states.samples()
    assert np.std(samples['position'] - Q0) == pytest.approx(0.001, rel=0.1)
    assert np.std(samples['velocity']) == pytest.approx(0.01, rel=0.1)
    assert not samples['effort'].any()


def test_a_push_moves_the_held_arm_away(ros):
    # A long command_timeout: on a loaded machine one gap of 0.1 s (the default) in the node's
    # commands drops the arm for a moment, and gravity compensation then lets it coast; this
    # test is about the push (the timeout has a test of its own).
    parameters = {'initial_positions': Q0, 'command_timeout': 10.0}
    with closed_loop(CONFIG / 'seed_robot.yaml', arm_parameters=parameters,
                     domain_id=ros.domain_id) as loop:
        talker = Talker(loop.ros, loop.namespace)
        try:
            start = loop.states.wait_released(START_TIMEOUT)
            assert loop.states.wait_seconds(start, 0.5)
            still = loop.states.samples(start)['position']
            push = WrenchStamped()
            push.header.frame_id = 'joint6'
            push.wrench.force.x = 20.0
            talker.wrench.publish(push)
            assert loop.states.wait_for(lambda recorder: np.abs(
                recorder.samples(start)['position'][-1] - Q0).max() > 0.05, START_TIMEOUT)
        finally:
            talker.destroy()
        output = loop.arm.output
    assert np.abs(still - Q0).max() < 1e-6, output


def test_robot_description_mode(arm, ros):
    process = RosProcess('simulate_arm', '-p', 'model_source:=robot_description', '-p',
                         'gravity:=[0.0,-9.81,0.0]', domain_id=ros.domain_id)
    talker = Talker(ros, process.namespace)
    states = JointStateRecorder(ros, process.namespace)
    try:
        assert wait_for(lambda: 'waiting for the URDF on robot_description' in process.output,
                        START_TIMEOUT), process.output
        talker.description.publish(String(data=(CONFIG / 'planar_2r.urdf').read_text()))
        assert states.wait_for(lambda recorder: len(recorder) > 10, START_TIMEOUT), \
            process.output
        assert 'simulating robot_description: 2 joints (shoulder, elbow)' in process.output
    finally:
        assert process.stop() == 0
        states.destroy()
        talker.destroy()


def test_realtime_priority_is_applied_or_says_why_not(arm):
    process, states, _ = arm('-p', 'realtime_priority:=10')
    assert wait_for(lambda: 'stepping thread' in process.output and 'executor thread'
                    in process.output, START_TIMEOUT), process.output
    for thread in ('stepping', 'executor'):
        applied = f'the {thread} thread runs with SCHED_FIFO priority 10' in process.output
        refused = f'realtime_priority 10: the {thread} thread keeps normal scheduling' \
            'efforts for the 6 joints' in process.output
        assert applied != refused, process.output


@pytest.mark.parametrize('arguments, message', [
    (['-p', 'rate_hz:=0.5'], 'rate_hz: must be >= 1.0, got 0.5'),
    (['-p', 'initial_positions:=[0.1,0.2]'], 'initial_positions: must list 6 positions'),
    (['-p', 'friction:=tanh'], 'friction: must be one of model, mujoco, none'),
    (['--params-file', str(CONFIG / 'forward_command_controller.yaml')],
     'no entry applies to node'),
])
def test_bad_parameters_exit_1_with_one_line(arguments, message, tmp_path):
    result = subprocess.run([sys.executable, '-m', 'inverse_dynamics.node.simulate_arm_node',
                             '--ros-args', *arguments], capture_output=True, text=True,
                            timeout=START_TIMEOUT, cwd=Path(tmp_path))
    assert result.returncode == 1, result.stdout + result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith('simulate_arm:')]
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert 'Traceback' not in result.stderr
