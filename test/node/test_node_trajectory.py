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
Planned trajectories with efforts, a commanded tip wrench, and the switches that keep it safe.

Everything over real DDS; the expected numbers come from the core (inverse_dynamics,
wrench_efforts), which the core tests check against Pinocchio.
"""

import math
import signal
import time

from inverse_dynamics import inverse_dynamics, model_from_node_parameters
from inverse_dynamics.mathematics.dynamics import friction_vector, wrench_efforts
from inverse_dynamics.testing import Probe, wait_for
from node_support import (
    assert_answer, joint_state, JOINTS, SEED_MODEL, seed_parameters, START_TIMEOUT)
import numpy as np
import pytest
from seed_case import Q, QD

pytestmark = pytest.mark.dds
ORDER = ('joint4', 'joint1', 'joint6', 'joint3', 'joint5', 'joint2')  # shuffled


def trajectory(points=20, order=ORDER, seed=1, velocities=True, accelerations=True):
    """Return a JointTrajectory of random points in order, and its arrays in model order."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-1.5, 1.5, (3, points, 6))
    message = JointTrajectory()
    message.header.frame_id = 'base'
    message.header.stamp.sec = 42
    message.joint_names = list(order)
    column = [JOINTS.index(name) for name in order]
    for k in range(points):
        point = JointTrajectoryPoint()
        point.positions = q[k, column].tolist()
        if velocities:
            point.velocities = qd[k, column].tolist()
        if accelerations:
            point.accelerations = qdd[k, column].tolist()
        point.time_from_start = Duration(sec=k // 10, nanosec=(k % 10) * 100_000_000)
        message.points.append(point)
    return message, q, qd if velocities else 0 * qd, qdd if accelerations else 0 * qdd


def check_trajectory_answer(answer, sent, q, qd, qdd, model=SEED_MODEL, tolerance=1e-9):
    assert tuple(answer.joint_names) == tuple(sent.joint_names)
    assert answer.header == sent.header
    assert len(answer.points) == len(sent.points)
    column = [model.joint_names.index(name) for name in sent.joint_names]
    for k, (got, given) in enumerate(zip(answer.points, sent.points)):
        for field in ('positions', 'velocities', 'accelerations'):
            assert list(getattr(got, field)) == list(getattr(given, field))
        assert got.time_from_start == given.time_from_start
        expected = inverse_dynamics(model, q[k], qd[k], qdd[k])
        np.testing.assert_allclose(got.effort, expected[column], rtol=0, atol=tolerance)


def test_a_trajectory_comes_back_with_the_core_s_efforts(make_node):
    node, probe = make_node(seed_parameters())
    sent, q, qd, qdd = trajectory()
    check_trajectory_answer(probe.exchange_trajectory(sent), sent, q, qd, qdd)
    assert node.statistics.trajectories['published'] == 1
    assert node.statistics.trajectories['missing_acceleration'] == 0


def test_missing_velocities_and_accelerations_mean_zeros_and_are_counted(make_node):
    node, probe = make_node(seed_parameters())
    sent, q, qd, qdd = trajectory(velocities=False, accelerations=False)
    check_trajectory_answer(probe.exchange_trajectory(sent), sent, q, qd, qdd)
    assert node.statistics.trajectories['missing_acceleration'] == 1
    values = {item.key: item.value for item in node.diagnostic_status().values}
    assert values['trajectories.missing_acceleration'] == '1'


def test_trajectory_efforts_are_saturated_with_the_payload_friction_and_switches(make_node):
    changes = {'joint1.effort_limit': 2.0, 'payload.mass': 1.5, 'joint2.friction.viscous': 0.7,
               'joint2.friction.coulomb': 0.3, 'include_coriolis': False}
    node, probe = make_node(seed_parameters(**changes))
    model = model_from_node_parameters(seed_parameters(**changes))
    sent, q, qd, qdd = trajectory(seed=4)
    answer = probe.exchange_trajectory(sent)
    column = [JOINTS.index(name) for name in sent.joint_names]
    for k, point in enumerate(answer.points):
        rigid = inverse_dynamics(model, q[k], 0 * qd[k], qdd[k], include_friction=False)
        expected = np.clip(rigid + friction_vector(model, qd[k]), -model.effort_limits,
                           model.effort_limits)
        np.testing.assert_allclose(point.effort, expected[column], rtol=0, atol=1e-9)
    assert node.statistics.trajectories['saturated_efforts'] > 0


def _change(field, point, value, joint='joint4'):
    def change(message):
        values = list(getattr(message.points[point], field))
        values[ORDER.index(joint)] = value
        setattr(message.points[point], field, values)
    return change


def _names(names):
    def change(message):
        message.joint_names = list(names)
    return change


def _short(field, point):
    def change(message):
        setattr(message.points[point], field, list(getattr(message.points[point], field))[:-1])
    return change


BAD_TRAJECTORIES = {
    'lacks a model joint': (_names(ORDER[:-1]), 'missing_joint'),
    'names a joint twice': (_names(ORDER[:-1] + ('joint4',)), 'duplicate_names'),
    'names a joint the model lacks': (_names(ORDER[:-1] + ('gripper',)), 'unknown_joint'),
    'positions too short': (_short('positions', 3), 'length_mismatch'),
    'velocities too short': (_short('velocities', 0), 'length_mismatch'),
    'NaN acceleration': (_change('accelerations', 5, math.nan), 'non_finite'),
    'infinite position': (_change('positions', 2, math.inf), 'non_finite'),
    # joint1's velocity enters C qd (the seed robot's dq3..dq6 do not)
    'overflowing efforts': (_change('velocities', 1, 1e200, 'joint1'), 'non_finite_effort'),
}


@pytest.mark.parametrize('case', BAD_TRAJECTORIES)
def test_a_bad_trajectory_is_dropped_with_its_reason_and_the_next_is_answered(make_node, case):
    change, reason = BAD_TRAJECTORIES[case]
    node, probe = make_node(seed_parameters())
    bad, *_ = trajectory(points=8)
    change(bad)
    sent, q, qd, qdd = trajectory(seed=2)
    probe.exchange_trajectory(sent)  # connected
    probe.trajectory_publisher.publish(bad)
    drops = node.statistics.trajectory_drops
    assert wait_for(lambda: drops[reason] == 1), drops
    assert sum(drops.values()) == 1
    check_trajectory_answer(probe.exchange_trajectory(sent), sent, q, qd, qdd)
    assert node.statistics.trajectories['published'] == 2


def wrench_stamped(wrench, frame=''):
    from geometry_msgs.msg import WrenchStamped

    message = WrenchStamped()
    message.header.frame_id = frame
    force, torque = message.wrench.force, message.wrench.torque
    force.x, force.y, force.z, torque.x, torque.y, torque.z = map(float, wrench)
    return message


@pytest.mark.parametrize('frame, axes', [('', 'tip'), ('joint6', 'tip'), ('base', 'base')])
def test_a_tip_wrench_changes_tau_by_exactly_j_transpose_w(make_node, frame, axes):
    node, probe = make_node(seed_parameters(acceleration_source='zero', wrench_timeout=0.0))
    plain, _ = probe.connect(joint_state())
    wrench = [3.0, -2.0, 5.0, 0.4, 0.1, -0.3]
    probe.wrench_publisher.publish(wrench_stamped(wrench, frame))
    assert wait_for(lambda: node.statistics.wrenches['accepted'] == 1)
    torques, commands = probe.exchange(joint_state())
    expected = np.array(plain.effort) + wrench_efforts(SEED_MODEL, Q, wrench, axes)
    assert not np.allclose(expected, plain.effort, atol=1e-3)
    np.testing.assert_allclose(torques.effort, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(commands.data, expected, rtol=0, atol=1e-9)


def test_an_expired_wrench_stops_counting_and_a_bad_one_is_refused(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(seed_parameters(acceleration_source='zero', wrench_timeout=0.3))
    plain, _ = probe.connect(joint_state())
    probe.wrench_publisher.publish(wrench_stamped([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]))
    assert wait_for(lambda: node.statistics.wrenches['accepted'] == 1)
    pushed, _ = probe.exchange(joint_state())
    assert not np.allclose(pushed.effort, plain.effort, atol=1e-3)
    time.sleep(0.5)
    expired, _ = probe.exchange(joint_state())
    np.testing.assert_allclose(expired.effort, plain.effort, rtol=0, atol=1e-12)
    assert node.statistics.wrenches['expired'] == 1
    # Refused: an unknown frame, a non-finite value (one at a time: the queue keeps the latest
    # wrench only); the switch turns a valid one off.
    probe.wrench_publisher.publish(wrench_stamped([1.0] * 6, 'camera'))
    assert wait_for(lambda: node.statistics.wrenches['rejected'] == 1)
    probe.wrench_publisher.publish(wrench_stamped([math.nan] + [0.0] * 5))
    assert wait_for(lambda: node.statistics.wrenches['rejected'] == 2)
    node.set_parameters([Parameter('include_wrench', value=False)])
    probe.wrench_publisher.publish(wrench_stamped([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]))
    assert wait_for(lambda: node.statistics.wrenches['accepted'] == 2)
    off, _ = probe.exchange(joint_state())
    np.testing.assert_allclose(off.effort, plain.effort, rtol=0, atol=1e-12)


def test_enabled_false_silences_both_outputs_within_one_message(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    probe.connect(joint_state())
    sent, q, qd, qdd = trajectory()
    probe.exchange_trajectory(sent)
    assert node.set_parameters([Parameter('enabled', value=False)])[0].successful
    before, trajectories = probe.counts(), len(probe.trajectories)
    for _ in range(5):
        probe.publisher.publish(joint_state())
        probe.trajectory_publisher.publish(sent)
    assert wait_for(lambda: node.statistics.trajectories['received'] == 6)
    assert wait_for(lambda: node.statistics.received >= 5 + before[0])
    time.sleep(0.3)
    assert probe.counts() == before and len(probe.trajectories) == trajectories
    assert {item.key: item.value for item in node.diagnostic_status().values}['enabled'] == \
        'False'
    assert node.set_parameters([Parameter('enabled', value=True)])[0].successful
    assert_answer(probe.exchange(joint_state()), inverse_dynamics(SEED_MODEL, Q, QD, 0 * Q))
    check_trajectory_answer(probe.exchange_trajectory(sent), sent, q, qd, qdd)


def test_a_stale_input_reports_error_and_publishes_exactly_one_zero_command(make_node):
    from diagnostic_msgs.msg import DiagnosticStatus

    node, probe = make_node(seed_parameters(acceleration_source='zero', input_timeout=0.2,
                                            timeout_action='zero'))
    probe.connect(joint_state())  # its waits may already see one stale episode
    probe.exchange(joint_state())
    count = probe.counts()
    time.sleep(1.0)  # five timeouts' worth: still exactly one zero command
    assert probe.counts() == (count[0] + 1, count[1] + 1)
    np.testing.assert_array_equal(probe.commands[-1].data, np.zeros(6))
    np.testing.assert_array_equal(probe.torques[-1].effort, np.zeros(6))
    status = node.diagnostic_status()
    assert status.level == DiagnosticStatus.ERROR
    assert status.message == 'stale input: no joint_states accepted for more than 0.2 s'
    # A new input ends the episode; the next silence gives the next single zero command.
    probe.exchange(joint_state())
    assert node.diagnostic_status().level != DiagnosticStatus.ERROR
    time.sleep(0.6)
    assert probe.counts() == (count[0] + 3, count[1] + 3)


def test_the_default_timeout_action_holds_the_last_command(make_node):
    from diagnostic_msgs.msg import DiagnosticStatus

    node, probe = make_node(seed_parameters(acceleration_source='zero', input_timeout=0.2))
    probe.connect(joint_state())
    probe.exchange(joint_state())
    count = probe.counts()
    time.sleep(0.6)
    assert probe.counts() == count
    assert node.diagnostic_status().level == DiagnosticStatus.ERROR


def test_sigint_with_timeout_action_zero_publishes_one_zero_command(ros, node_process):
    process = node_process('-p', 'acceleration_source:=zero', '-p', 'timeout_action:=zero')
    probe = Probe(ros, process.namespace)
    try:
        probe.connect(joint_state(), timeout=START_TIMEOUT)
        count = probe.counts()
        process.process.send_signal(signal.SIGINT)
        assert process.wait() == 0, process.output
        assert wait_for(lambda: probe.counts() == (count[0] + 1, count[1] + 1))
        np.testing.assert_array_equal(probe.commands[-1].data, np.zeros(6))
    finally:
        probe.destroy()


def test_a_trajectory_from_a_separate_node_process_comes_back_with_the_core_s_efforts(
        ros, node_process):
    process = node_process()
    probe = Probe(ros, process.namespace)
    try:
        probe.connect(joint_state(), timeout=START_TIMEOUT)
        sent, q, qd, qdd = trajectory(points=50, seed=7)
        check_trajectory_answer(probe.exchange_trajectory(sent, timeout=START_TIMEOUT), sent,
                                q, qd, qdd)
        bad, *_ = trajectory(points=5)
        bad.joint_names = list(ORDER[:-1]) + ['gripper']
        probe.trajectory_publisher.publish(bad)
        check_trajectory_answer(probe.exchange_trajectory(sent), sent, q, qd, qdd)
        assert len(probe.trajectories) == 2
        process.process.send_signal(signal.SIGINT)
        assert process.wait() == 0
        assert 'joint_trajectory message (unknown_joint)' in process.output
    finally:
        probe.destroy()
