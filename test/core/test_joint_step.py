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
The node's per-message step without ROS: lookup by name, every drop reason, differentiation.

Messages are plain objects with the fields of sensor_msgs/JointState, holding array.array
buffers as rclpy's messages do; the outputs are compared with the core's functions.
"""

import array
import dataclasses
from types import SimpleNamespace

from inverse_dynamics import inverse_dynamics, load_model
from inverse_dynamics.mathematics.differentiation import Differentiator
from inverse_dynamics.node.joint_step import DROP_REASONS, ERROR, JointStep, OK, Statistics, WARN
from inverse_dynamics.node.options import NODE_OPTIONS
import numpy as np
import pytest
from seed_case import Q, QD, SEED_FILE
from sinusoid import (
    effort_bound, QD_ERROR_DIFFERENTIATED, QDD_ERROR_DIFFERENTIATED, QDD_ERROR_MEASURED_VELOCITY,
    stamps, T0_NS, trajectory)

MODEL = load_model(SEED_FILE)
JOINTS = MODEL.joint_names
DEFAULTS = {option.name: option.default for option in NODE_OPTIONS}
# Input order: shuffled, with joints that are not in the model.
SHUFFLED = ('gripper_finger', 'joint4', 'joint1', 'joint6', 'camera_pan', 'joint3', 'joint5',
            'joint2')


def joint_state(q=Q, qd=QD, stamp_ns=1_000_000_000, order=SHUFFLED):
    """Return a JointState-like object of model-order q, qd sent in ``order`` (None: no qd)."""
    values = {name: (float(q[i]), None if qd is None else float(qd[i]))
              for i, name in enumerate(JOINTS)}
    sec, nanosec = divmod(int(stamp_ns), 10**9)
    return SimpleNamespace(
        name=list(order),
        position=array.array('d', [values[name][0] if name in values else 0.25
                                   for name in order]),
        velocity=array.array('d', [] if qd is None else [
            values[name][1] if name in values else 0.5 for name in order]),
        effort=array.array('d'),
        header=SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=nanosec)))


def make_step(**options):
    buffers = [array.array('d', bytes(8 * MODEL.dof)) for _ in range(4)]
    values = dict(DEFAULTS, **options)
    step = JointStep(MODEL, values, *buffers)
    differentiator = Differentiator(MODEL.dof, values['acceleration_filter_hz'],
                                    values['max_stamp_gap'])
    return step, differentiator, buffers


def _without(name):
    def change(message):
        index = message.name.index(name)
        del message.name[index], message.position[index], message.velocity[index]
    return change


def _set(field, name, value):
    def change(message):
        getattr(message, field)[message.name.index(name)] = value
    return change


def _duplicate(message):
    message.name.append('joint2')
    message.position.append(0.0)
    message.velocity.append(0.0)


def _assign(field, values):
    def change(message):
        setattr(message, field, array.array('d', values))
    return change


def _empty(message):
    message.name = []
    message.position, message.velocity = array.array('d'), array.array('d')


BAD_MESSAGES = {
    'missing joint': (_without('joint3'), 'missing_joint',
                      'missing model joints: joint3; the message names: gripper_finger, joint4, '
                      'joint1, joint6, camera_pan, joint5, joint2'),
    'no names at all': (_empty, 'missing_joint', 'missing model joints: joint1, joint2, joint3, '
                        'joint4, joint5, joint6; the message names: none'),
    'duplicate name': (_duplicate, 'duplicate_names', 'duplicate joint names: joint2'),
    'position shorter than name': (_assign('position', [0.1] * 7), 'length_mismatch',
                                   '7 positions for 8 names'),
    'velocity longer than name': (_assign('velocity', [0.1] * 9), 'length_mismatch',
                                  '9 velocities for 8 names'),
    'empty velocity': (_assign('velocity', []), 'missing_velocity', 'empty velocity'),
    'NaN position': (_set('position', 'joint5', float('nan')), 'non_finite',
                     'non-finite position'),
    'infinite velocity': (_set('velocity', 'joint2', float('-inf')), 'non_finite',
                          'non-finite velocity'),
    'overflowing efforts': (_set('velocity', 'joint1', 1e200), 'non_finite_effort',
                            'efforts overflowed'),
}


def test_accepted_message_gives_the_core_efforts_in_model_order():
    step, differentiator, (position, velocity, effort, command) = make_step(
        acceleration_source='zero')
    assert step.compute(joint_state(), differentiator) is None
    expected = inverse_dynamics(MODEL, Q, QD, np.zeros(6))
    np.testing.assert_allclose(effort, expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(command, effort)
    np.testing.assert_array_equal(position, Q)
    np.testing.assert_array_equal(velocity, QD)
    assert step.saturated is None


@pytest.mark.parametrize('case', BAD_MESSAGES)
def test_bad_message_is_dropped_with_its_reason_and_leaves_no_trace(case):
    change, reason, detail = BAD_MESSAGES[case]
    step, differentiator, (_, _, effort, _) = make_step()
    assert step.compute(joint_state(stamp_ns=3_000_000_000), differentiator) is None
    published = np.array(effort)
    bad = joint_state(stamp_ns=3_001_000_000)
    change(bad)
    problem = step.compute(bad, differentiator)
    assert problem is not None and problem[0] == reason, problem
    assert reason in DROP_REASONS
    assert detail in problem[1]
    if reason != 'non_finite_effort':  # the others are found before anything is computed
        np.testing.assert_array_equal(effort, published)
    # The next good message differences against the last accepted one (3.000 s).
    qd = QD + 0.01
    assert step.compute(joint_state(qd=qd, stamp_ns=3_002_000_000), differentiator) is None
    np.testing.assert_allclose(effort, inverse_dynamics(MODEL, Q, qd, (qd - QD) / 0.002),
                               rtol=0, atol=1e-9)


def test_a_message_of_other_names_is_dropped_naming_the_missing_and_the_arrived_ones():
    step, differentiator, _ = make_step()
    message = joint_state(order=JOINTS)
    message.name = ['a', 'b', 'c', 'd', 'e', 'f']
    assert step.compute(message, differentiator) == (
        'missing_joint', 'missing model joints: joint1, joint2, joint3, joint4, joint5, joint6; '
        'the message names: a, b, c, d, e, f')


def test_efforts_of_another_length_or_none_are_no_reason_to_drop():
    # tau does not use them (the external-torque observer skips such a message on its own).
    step, differentiator, (_, _, effort, _) = make_step(acceleration_source='zero')
    for efforts in ([0.0, 1.0], [float('nan')] * 8, []):
        message = joint_state()
        message.effort = array.array('d', efforts)
        assert step.compute(message, differentiator) is None
        np.testing.assert_allclose(effort, inverse_dynamics(MODEL, Q, QD, np.zeros(6)),
                                   atol=1e-12)


def test_non_finite_values_of_unrelated_joints_are_ignored():
    step, differentiator, (_, _, effort, _) = make_step(acceleration_source='zero')
    message = joint_state()
    message.position[message.name.index('camera_pan')] = float('nan')
    message.velocity[message.name.index('gripper_finger')] = float('inf')
    assert step.compute(message, differentiator) is None
    np.testing.assert_allclose(effort, inverse_dynamics(MODEL, Q, QD, np.zeros(6)), atol=1e-12)


def _stream(step, differentiator, effort, velocity_out, count, with_velocity):
    answers, samples, resets = [], [], []
    for stamp in stamps(count):
        q, qd, qdd = trajectory((stamp - T0_NS) * 1e-9)
        samples.append((q, qd, qdd))
        assert step.compute(joint_state(q=q, qd=qd if with_velocity else None, stamp_ns=stamp),
                            differentiator) is None
        resets.append(step.reset)
        answers.append((np.array(effort), np.array(velocity_out)))
    return answers, samples, resets


def test_sinusoid_with_measured_velocity_within_the_bound():
    step, differentiator, (_, velocity, effort, _) = make_step()
    answers, samples, resets = _stream(step, differentiator, effort, velocity, 300, True)
    q, qd, _ = samples[0]
    np.testing.assert_allclose(answers[0][0], inverse_dynamics(MODEL, q, qd, 0 * q), atol=1e-9)
    worst = 0.0
    for (efforts, _), (q, qd, qdd) in zip(answers[2:], samples[2:]):
        tolerance = effort_bound(q, qd, QDD_ERROR_MEASURED_VELOCITY)
        error = np.abs(efforts - inverse_dynamics(MODEL, q, qd, qdd))
        assert np.all(error <= tolerance), (error, tolerance)
        worst = max(worst, np.max(np.abs(inverse_dynamics(MODEL, q, qd, qdd)
                                         - inverse_dynamics(MODEL, q, qd, 0 * q)) / tolerance))
    assert worst > 20  # the bound is tight enough to mean something
    assert resets == [None] * 300


def test_sinusoid_with_differentiated_velocity_within_the_bound():
    step, differentiator, (_, velocity, effort, _) = make_step(velocity_source='differentiate')
    answers, samples, _ = _stream(step, differentiator, effort, velocity, 300, False)
    np.testing.assert_array_equal(answers[0][1], 0.0)
    for (efforts, velocities), (q, qd, qdd) in zip(answers[3:], samples[3:]):
        assert np.all(np.abs(velocities - qd) <= 1.01 * QD_ERROR_DIFFERENTIATED + 1e-12)
        error = np.abs(efforts - inverse_dynamics(MODEL, q, qd, qdd))
        assert np.all(error <= effort_bound(q, qd, QDD_ERROR_DIFFERENTIATED,
                                            QD_ERROR_DIFFERENTIATED))


@pytest.mark.parametrize('fed_back', [False, True], ids=['default', 'asked'])
def test_commands_leave_the_measured_acceleration_out_unless_asked(fed_back):
    step, differentiator, (_, _, effort, command) = make_step(
        command_measured_acceleration=fed_back)
    assert step.compute(joint_state(stamp_ns=1_000_000_000), differentiator) is None
    qd2 = QD + 0.01
    assert step.compute(joint_state(qd=qd2, stamp_ns=1_001_000_000), differentiator) is None
    qdd = (qd2 - QD) / 0.001
    np.testing.assert_allclose(effort, inverse_dynamics(MODEL, Q, qd2, qdd), atol=1e-9)
    expected = inverse_dynamics(MODEL, Q, qd2, qdd if fed_back else 0 * qdd)
    np.testing.assert_allclose(command, expected, rtol=0, atol=1e-9)
    if not fed_back:  # the two differ by M qdd, which is not small here
        assert np.abs(np.array(effort) - np.array(command)).max() > 1.0


def test_saturation_of_the_command_alone_is_flagged():
    # M qdd pulls joint2's effort inside its limit; the command without it is clipped.
    qdd = np.zeros(6)
    qdd[1] = -np.sign(inverse_dynamics(MODEL, Q, QD, np.zeros(6))[1]) * 2.0
    qd2 = QD + qdd * 0.001
    with_inertia = inverse_dynamics(MODEL, Q, qd2, qdd)[1]
    without = inverse_dynamics(MODEL, Q, qd2, np.zeros(6))[1]
    assert abs(with_inertia) < abs(without)
    bound = (abs(with_inertia) + abs(without)) / 2.0
    joints = list(MODEL.joints)
    joints[1] = dataclasses.replace(joints[1], effort_limit=bound)
    model = dataclasses.replace(MODEL, joints=tuple(joints))
    buffers = [array.array('d', bytes(8 * 6)) for _ in range(4)]
    step = JointStep(model, DEFAULTS, *buffers)
    differentiator = Differentiator(6)
    assert step.compute(joint_state(stamp_ns=1_000_000_000), differentiator) is None
    assert step.compute(joint_state(qd=qd2, stamp_ns=1_001_000_000), differentiator) is None
    assert buffers[2][1] == pytest.approx(with_inertia, abs=1e-9)  # joint_torques: inside
    assert abs(buffers[3][1]) == pytest.approx(bound, rel=1e-12)  # effort_commands: clipped
    assert step.saturated is not None and list(np.flatnonzero(step.saturated)) == [1]


def test_term_switches_and_zero_velocity_source():
    step, differentiator, (_, velocity, effort, _) = make_step(
        velocity_source='zero', include_gravity=False, acceleration_source='zero')
    assert step.compute(joint_state(), differentiator) is None
    np.testing.assert_array_equal(velocity, 0.0)
    np.testing.assert_allclose(effort, inverse_dynamics(MODEL, Q, np.zeros(6), np.zeros(6),
                                                        include_gravity=False), atol=1e-15)


def test_statistics_count_throttle_and_report():
    statistics = Statistics()
    options = dict(DEFAULTS)
    level, message, values = statistics.report(MODEL, options)
    assert (level, message) == (OK, 'ok')
    statistics.received_one()
    first = statistics.drop('missing_joint', 'missing model joints: joint3')
    assert first.startswith('dropped a joint_states message (missing_joint): missing model')
    assert statistics.drop('missing_joint', 'again') is None  # throttled
    level, message, values = statistics.report(MODEL, options)
    assert level == WARN
    assert message == ('2 inputs dropped (missing_joint 2), 0 outputs saturated in the last '
                       'period; the last drop: again')
    values = dict(values)
    assert values['dropped.missing_joint'] == '2'
    assert values['last_drop'] == 'missing_joint: again'
    assert values['messages_received'] == '1'
    assert values['velocity_source'] == 'message'
    assert statistics.report(None, options)[0] == ERROR


def test_the_diagnostics_summary_names_the_reasons_of_the_period_and_its_last_drop():
    statistics = Statistics()
    options = dict(DEFAULTS)
    statistics.drop('missing_joint', 'missing model joints: joint3; the message names: joint1')
    statistics.drop_trajectory('unknown_joint', 'joints the model does not have: tool')
    statistics.drop('non_finite', 'non-finite position: [nan]')
    statistics.saturate(JOINTS, np.array([True] + [False] * 5))
    level, message, values = statistics.report(MODEL, options)
    assert (level, message) == (WARN, (
        '3 inputs dropped (missing_joint 1, trajectory unknown_joint 1, non_finite 1), 1 outputs '
        'saturated in the last period; the last drop: non-finite position: [nan]'))
    assert dict(values)['last_drop'] == 'non_finite: non-finite position: [nan]'
    # A quiet period is ok again; the last drop stays on record.
    level, message, values = statistics.report(MODEL, options)
    assert (level, message) == (OK, 'ok')
    assert dict(values)['last_drop'] == 'non_finite: non-finite position: [nan]'
    assert dict(Statistics().report(MODEL, options)[2])['last_drop'] == 'none'


def test_one_warning_throttle_for_all_reasons_counts_what_it_held_back(monkeypatch):
    import inverse_dynamics.node.joint_step as joint_step

    now = [100.0]
    monkeypatch.setattr(joint_step.time, 'monotonic', lambda: now[0])
    statistics = Statistics()
    assert statistics.drop('missing_joint', 'missing model joints: joint3') is not None
    # Different reasons within the period: held back, not one line each.
    assert statistics.drop('non_finite', 'non-finite position') is None
    assert statistics.reset('gap') is None
    assert statistics.saturate(JOINTS, np.array([True] + [False] * 5)) is None
    assert statistics.drop('non_finite', 'non-finite velocity') is None
    now[0] += joint_step.WARNING_PERIOD
    warning = statistics.drop('duplicate_names', 'duplicate joint names: joint2')
    assert warning == (
        'dropped a joint_states message (duplicate_names): duplicate joint names: joint2; also '
        'since the last warning: dropped non_finite 2, differentiation restarts (gap) 1, '
        'saturated outputs 1 (at most one warning per 5 s; totals on /diagnostics)')
    assert statistics.drops['non_finite'] == 2 and statistics.resets['gap'] == 1
