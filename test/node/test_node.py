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

"""The node in-process over real DDS: efforts against the core, bad input, parameters, modes."""

import re

from inverse_dynamics import (
    ConfigError, gravity_vector, inverse_dynamics, mass_and_coriolis, model_from_node_parameters,
    model_to_parameters)
from inverse_dynamics.node.configuration import MEASURED_ACCELERATION_WARNING
from inverse_dynamics.testing import TIMEOUT, unique_namespace, wait_for
from node_support import assert_answer, joint_state, JOINTS, SEED, SEED_MODEL, seed_parameters
import numpy as np
import pytest
from seed_case import C_QD_PLUS_G as SEED_C_QD_PLUS_G, CONFIG, Q, QD

pytestmark = pytest.mark.dds


def test_seed_state_with_zero_acceleration_gives_the_seed_numbers(make_node):
    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    answer = probe.connect(joint_state(stamp_ns=1_234_567_890))
    expected = inverse_dynamics(SEED_MODEL, Q, QD, np.zeros(6))
    np.testing.assert_allclose(expected, SEED_C_QD_PLUS_G, rtol=0, atol=1e-8)
    assert_answer(answer, expected, stamp_ns=1_234_567_890)
    np.testing.assert_allclose(answer[0].effort, SEED_C_QD_PLUS_G, rtol=0, atol=1e-8)
    assert answer[0].header.frame_id == 'base'
    assert sum(dict(node.statistics.drops).values()) == 0
    # Nothing is differentiated, so repeated stamps (connect resends) are no stamp faults.
    answer = probe.exchange(joint_state(stamp_ns=1_234_567_890))
    assert_answer(answer, expected, stamp_ns=1_234_567_890)
    assert sum(dict(node.statistics.resets).values()) == 0


def test_differentiated_acceleration_equals_the_core(make_node):
    node, probe = make_node(SEED)
    first = probe.connect(joint_state(stamp_ns=2_000_000_000))
    # The first sample has no acceleration yet: tau = C qd + g.
    assert_answer(first, inverse_dynamics(SEED_MODEL, Q, QD, np.zeros(6)))
    qd2 = QD + np.array([0.004, -0.002, 0.01, 0.02, -0.03, 0.006])
    q2 = Q + 0.001
    second = probe.exchange(joint_state(q=q2, qd=qd2, stamp_ns=2_002_000_000))
    qdd = (qd2 - QD) / 0.002
    # effort_commands leave the measured acceleration's M qdd out (the safe default).
    assert_answer(second, inverse_dynamics(SEED_MODEL, q2, qd2, qdd), q=q2, qd=qd2,
                  stamp_ns=2_002_000_000,
                  command=inverse_dynamics(SEED_MODEL, q2, qd2, np.zeros(6)))


def test_measured_acceleration_in_the_commands_only_when_asked_and_warned_once(make_node):
    node, probe = make_node(seed_parameters(command_measured_acceleration=True))
    probe.connect(joint_state(stamp_ns=2_000_000_000))
    qd2 = QD + np.array([0.004, -0.002, 0.01, 0.02, -0.03, 0.006])
    second = probe.exchange(joint_state(qd=qd2, stamp_ns=2_002_000_000))
    expected = inverse_dynamics(SEED_MODEL, Q, qd2, (qd2 - QD) / 0.002)
    assert_answer(second, expected, qd=qd2, command=expected)
    assert MEASURED_ACCELERATION_WARNING in node._logged_warnings


def test_best_effort_publisher_is_answered(make_node):
    node, probe = make_node(seed_parameters(acceleration_source='zero'), reliable_input=False)
    assert_answer(probe.connect(joint_state()), SEED_C_QD_PLUS_G, tolerance=1e-8)


def test_queue_depths_default_to_100_and_are_overridable(make_node):
    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    prefix = f'qos_overrides.{node.get_namespace()}'
    assert node.get_parameter(f'{prefix}/joint_states.subscription.depth').value == 100
    assert node.get_parameter(f'{prefix}/joint_states.subscription.reliability').value == \
        'best_effort'
    assert node.get_parameter(f'{prefix}/joint_torques.publisher.depth').value == 100
    assert node.get_parameter(f'{prefix}/effort_commands.publisher.reliability').value == \
        'reliable'
    # A reliable publisher still connects to the best-effort subscription.
    assert_answer(probe.connect(joint_state()), SEED_C_QD_PLUS_G, tolerance=1e-8)


def test_default_robot_without_joints_parameter(make_node):
    node, probe = make_node({'acceleration_source': 'zero', 'joint2.mass': 2.5})
    # The embedded seed robot, with the one override applied on top.
    expected_model = model_from_node_parameters(seed_parameters(**{'joint2.mass': 2.5}))
    assert node.model.joint_names == JOINTS
    assert model_to_parameters(node.model) == model_to_parameters(expected_model)
    assert_answer(probe.connect(joint_state()),
                  inverse_dynamics(expected_model, Q, QD, np.zeros(6)))


def _without(name):
    def change(message):
        index = list(message.name).index(name)
        message.name = [n for i, n in enumerate(message.name) if i != index]
        message.position = [v for i, v in enumerate(message.position) if i != index]
        message.velocity = [v for i, v in enumerate(message.velocity) if i != index]
    return change


def _set(field, name, value):
    def change(message):
        values = list(getattr(message, field))
        values[list(message.name).index(name)] = value
        setattr(message, field, values)
    return change


def _duplicate(message):
    message.name = list(message.name) + ['joint2']
    message.position = list(message.position) + [0.0]
    message.velocity = list(message.velocity) + [0.0]


def _assign(field, value):
    def change(message):
        setattr(message, field, value)
    return change


def _empty(message):
    message.name, message.position, message.velocity = [], [], []


BAD_MESSAGES = {
    'missing joint': (_without('joint3'), 'missing_joint'),
    'no names at all': (_empty, 'missing_joint'),
    'duplicate name': (_duplicate, 'duplicate_names'),
    'position shorter than name': (_assign('position', [0.1] * 7), 'length_mismatch'),
    'velocity longer than name': (_assign('velocity', [0.1] * 9), 'length_mismatch'),
    'empty velocity': (_assign('velocity', []), 'missing_velocity'),
    'NaN position': (_set('position', 'joint5', float('nan')), 'non_finite'),
    'infinite velocity': (_set('velocity', 'joint2', float('-inf')), 'non_finite'),
    'overflowing efforts': (_set('velocity', 'joint1', 1e200), 'non_finite_effort'),
}


@pytest.mark.parametrize('case', BAD_MESSAGES)
def test_bad_message_is_dropped_and_counted(make_node, case):
    change, reason = BAD_MESSAGES[case]
    node, probe = make_node(SEED)
    probe.connect(joint_state(stamp_ns=3_000_000_000))
    before = dict(node.statistics.drops)
    bad = joint_state(stamp_ns=3_001_000_000)
    change(bad)
    probe.publisher.publish(bad)
    drops = node.statistics.drops
    assert wait_for(lambda: drops[reason] == before[reason] + 1), drops
    assert sum(dict(node.statistics.drops).values()) == sum(before.values()) + 1
    # The drop did not touch the differentiation: the next good message differences against
    # the last accepted one (3.000 s), and it is the only message answered since.
    published = probe.counts()
    qd = QD + 0.01
    answer = probe.exchange(joint_state(qd=qd, stamp_ns=3_002_000_000))
    assert probe.counts() == (published[0] + 1, published[1] + 1)
    assert_answer(answer, inverse_dynamics(SEED_MODEL, Q, qd, (qd - QD) / 0.002), qd=qd,
                  stamp_ns=3_002_000_000, command=inverse_dynamics(SEED_MODEL, Q, qd, 0 * Q))


def test_non_finite_values_of_unrelated_joints_are_ignored(make_node):
    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    answer = probe.connect(joint_state(extra=(float('nan'), float('inf'))))
    assert_answer(answer, SEED_C_QD_PLUS_G, tolerance=1e-8)
    assert sum(dict(node.statistics.drops).values()) == 0


def _set_parameters_over_dds(probe, namespace, parameters):
    """Call the node's set_parameters service like ``ros2 param set`` does; return results."""
    from rcl_interfaces.srv import SetParameters

    client = probe.node.create_client(SetParameters, f'{namespace}/inverse_dynamics/'
                                                     'set_parameters')
    try:
        assert client.wait_for_service(timeout_sec=TIMEOUT)
        future = client.call_async(SetParameters.Request(
            parameters=[parameter.to_parameter_msg() for parameter in parameters]))
        assert wait_for(future.done)
        return future.result().results
    finally:
        probe.node.destroy_client(client)


def test_live_parameter_change_accepted_over_the_parameter_service(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    probe.connect(joint_state())
    namespace = node.get_namespace()
    # An integer for a double parameter, as `ros2 param set joint2.mass 3` sends it.
    results = _set_parameters_over_dds(probe, namespace, [Parameter('joint2.mass', value=3)])
    assert results[0].successful, results[0].reason
    heavier = model_from_node_parameters(seed_parameters(**{'joint2.mass': 3.0}))
    expected = inverse_dynamics(heavier, Q, QD, np.zeros(6))
    assert not np.allclose(expected, SEED_C_QD_PLUS_G, atol=1e-3)
    assert_answer(probe.exchange(joint_state()), expected)
    # A float option given as an integer is accepted too (converted before the type check).
    results = _set_parameters_over_dds(probe, namespace, [Parameter('max_stamp_gap', value=1)])
    assert results[0].successful, results[0].reason
    assert node.get_parameter('max_stamp_gap').value == 1.0


REJECTED = {
    'negative mass': ('joint2.mass', -1.0, 'joint2.mass: must be >= 0'),
    'mass of the wrong type': ('joint2.mass', 'heavy', 'joint2.mass: must be a number'),
    'zero axis': ('joint4.axis', [0.0, 0.0, 0.0], 'joint4.axis: must be a non-zero vector'),
    'unknown mode': ('acceleration_source', 'guess', 'acceleration_source: must be one of'),
    'negative filter': ('acceleration_filter_hz', -3.0, 'acceleration_filter_hz: must be >='),
    'read-only model source': ('model_source', 'robot_description', 'read-only'),
    'read-only joint list': ('joints', list(reversed(JOINTS)), 'read-only'),
    'huge diagnostics period': ('diagnostics_period', 1e300, 'diagnostics_period: must be <='),
    'tiny diagnostics period': ('diagnostics_period', 1e-12,
                                'diagnostics_period: must be 0 (off) or >= 0.01'),
}


def test_huge_stamp_gap_is_accepted_and_the_node_keeps_answering(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(SEED)
    probe.connect(joint_state(stamp_ns=5_000_000_000))
    assert node.set_parameters([Parameter('max_stamp_gap', value=1e300)])[0].successful
    answer = probe.exchange(joint_state(stamp_ns=5_000_000_000 + 10 ** 15))
    assert_answer(answer, inverse_dynamics(SEED_MODEL, Q, QD, np.zeros(6)))


@pytest.mark.parametrize('case', REJECTED)
def test_live_parameter_change_rejected_keeps_the_old_model(make_node, case):
    from rclpy.parameter import Parameter

    name, value, reason = REJECTED[case]
    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    probe.connect(joint_state())
    old = node.get_parameter(name).value
    result = node.set_parameters([Parameter(name, value=value)])[0]
    assert not result.successful
    assert reason in result.reason
    assert node.get_parameter(name).value == old
    assert_answer(probe.exchange(joint_state()), SEED_C_QD_PLUS_G, tolerance=1e-8)


SWITCHES = [
    # (include_inertia, include_coriolis, include_gravity)
    (True, True, True),
    (False, False, True),   # gravity compensation
    (True, True, False),
    (True, False, True),
    (False, True, False),
]


def test_term_switches(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(SEED)
    probe.connect(joint_state(stamp_ns=4_000_000_000))
    qd2 = QD + np.array([0.01, 0.02, 0.03, -0.01, 0.02, 0.05])
    qdd = (qd2 - QD) / 0.001
    stamp = 5_000_000_000
    for inertia, coriolis_term, gravity in SWITCHES:
        results = node.set_parameters([
            Parameter('include_inertia', value=inertia),
            Parameter('include_coriolis', value=coriolis_term),
            Parameter('include_gravity', value=gravity)])
        assert all(result.successful for result in results)
        probe.exchange(joint_state(stamp_ns=stamp))
        answer = probe.exchange(joint_state(qd=qd2, stamp_ns=stamp + 1_000_000))
        stamp += 1_000_000_000
        expected = inverse_dynamics(SEED_MODEL, Q, qd2 if coriolis_term else np.zeros(6),
                                    qdd if inertia else np.zeros(6), include_gravity=gravity)
        command = inverse_dynamics(SEED_MODEL, Q, qd2 if coriolis_term else np.zeros(6),
                                   np.zeros(6), include_gravity=gravity)
        assert_answer(answer, expected, qd=qd2, command=command)
        if (inertia, coriolis_term, gravity) == (False, False, True):
            np.testing.assert_allclose(answer[0].effort, gravity_vector(SEED_MODEL, Q),
                                       rtol=0, atol=1e-9)
        if (inertia, coriolis_term, gravity) == (True, True, True):
            mass2, coriolis2 = mass_and_coriolis(SEED_MODEL, Q, qd2)
            np.testing.assert_allclose(
                answer[0].effort, mass2 @ qdd + coriolis2 @ qd2 + gravity_vector(SEED_MODEL, Q),
                rtol=0, atol=1e-9)


def test_effort_limits_saturate_and_count(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(seed_parameters(**{
        'acceleration_source': 'zero', 'joint1.effort_limit': 5.0,
        'joint2.effort_limit': 100.0}))
    torques, commands = probe.connect(joint_state())
    expected = SEED_C_QD_PLUS_G.copy()
    expected[0] = 5.0
    np.testing.assert_allclose(torques.effort, expected, rtol=0, atol=1e-8)
    np.testing.assert_allclose(commands.data, expected, rtol=0, atol=1e-8)
    assert dict(node.statistics.saturations).get('joint1', 0) >= 1
    assert 'joint2' not in dict(node.statistics.saturations)
    count = dict(node.statistics.saturations)['joint1']
    assert node.set_parameters([Parameter('gravity', value=[0.0, 9.81, 0.0])])[0].successful
    torques, _ = probe.exchange(joint_state())
    flipped = inverse_dynamics(model_from_node_parameters(seed_parameters(
        gravity=[0.0, 9.81, 0.0])), Q, QD, np.zeros(6))
    assert flipped[0] < -5.0
    assert torques.effort[0] == -5.0
    np.testing.assert_allclose(torques.effort[1:], flipped[1:], rtol=0, atol=1e-9)
    assert dict(node.statistics.saturations)['joint1'] == count + 1


def test_diagnostics_report_rates_times_drops_and_modes(make_node):
    from diagnostic_msgs.msg import DiagnosticStatus

    node, probe = make_node(seed_parameters(diagnostics_period=0.1))
    probe.connect(joint_state())
    bad = joint_state()
    _without('joint6')(bad)
    probe.publisher.publish(bad)
    assert wait_for(lambda: dict(node.statistics.drops)['missing_joint'] == 1)
    name = f'{node.get_namespace()}/inverse_dynamics: inverse dynamics'

    def report():
        with probe.lock:
            for array in reversed(probe.diagnostics):
                for status in array.status:
                    values = {item.key: item.value for item in status.values}
                    if status.name == name and values.get('dropped.missing_joint') == '1':
                        return status, values
        return None

    found = wait_for(report)
    assert found, 'no diagnostics with the drop'
    status, values = found
    for key in ('input_rate_hz', 'compute_time_mean_us', 'compute_time_max_us',
                'dropped.non_finite', 'saturated.joint1', 'differentiation_resets.gap'):
        assert key in values
    assert int(values['messages_published']) >= 1
    assert values['velocity_source'] == 'message'
    assert values['acceleration_source'] == 'differentiate'
    assert values['include_gravity'] == 'True'

    def statuses():
        with probe.lock:
            return [status for array in probe.diagnostics for status in array.status
                    if status.name == name]

    # The period with the drop is a warning; a period that published has real compute times.
    assert wait_for(lambda: any(status.level == DiagnosticStatus.WARN and 'dropped' in
                                status.message for status in statuses()))
    busy = [{item.key: float(item.value) for item in status.values
             if item.key.startswith(('output_rate', 'compute_time'))} for status in statuses()]
    busy = [values for values in busy if values['output_rate_hz'] > 0]
    assert busy
    for values in busy:
        assert values['compute_time_max_us'] >= values['compute_time_mean_us'] > 0.0


START_ERRORS = {
    'negative mass': ({'joint2.mass': -1.0}, 'joint2.mass: must be >= 0'),
    'unknown key': ({'joint2.colour': 'red'}, 'joint2.colour: unknown parameter'),
    'unknown mode': ({'velocity_source': 'guess'}, 'velocity_source: must be one of'),
    'bool option given a number': ({'include_gravity': 1}, 'include_gravity: must be a bool'),
    'negative gap': ({'max_stamp_gap': -0.5}, 'max_stamp_gap: must be >= 0.0'),
}


@pytest.mark.parametrize('case', START_ERRORS)
def test_invalid_start_configuration_raises_config_error(ros, case):
    from inverse_dynamics.node.inverse_dynamics_node import InverseDynamicsNode
    from rclpy.parameter import Parameter

    changes, message = START_ERRORS[case]
    overrides = [Parameter(name, value=value) for name, value in seed_parameters(
        **changes).items()]
    with pytest.raises(ConfigError, match=message.replace('.', r'\.')) as raised:
        InverseDynamicsNode(context=ros.context, namespace=unique_namespace(),
                            parameter_overrides=overrides)
    assert '\n' not in str(raised.value)


def test_example_controller_configuration_matches_the_seed_robot():
    import yaml

    document = yaml.safe_load((CONFIG / 'forward_command_controller.yaml').read_text())
    controllers = document['controller_manager']['ros__parameters']
    assert controllers['effort_controller']['type'] == \
        'forward_command_controller/ForwardCommandController'
    controller = document['effort_controller']['ros__parameters']
    assert controller['interface_name'] == 'effort'
    # Float64MultiArray has no names: the controller's joint order must be the model's.
    assert tuple(controller['joints']) == JOINTS


def test_non_finite_differentiated_velocity_is_dropped_even_without_coriolis(make_node):
    # Finite positions 1e308 apart differentiate to an infinite velocity, which is published
    # in joint_torques.velocity even when C qd is switched off: it must be dropped instead.
    node, probe = make_node(seed_parameters(velocity_source='differentiate',
                                            include_coriolis=False))
    huge = Q.copy()
    huge[0] = 1e308
    probe.connect(joint_state(q=huge, qd=None, stamp_ns=7_000_000_000))
    before = dict(node.statistics.drops)['non_finite']
    torques, commands = probe.counts()
    huge[0] = -1e308
    probe.publisher.publish(joint_state(q=huge, qd=None, stamp_ns=7_001_000_000))
    assert wait_for(lambda: dict(node.statistics.drops)['non_finite'] == before + 1)
    assert probe.counts() == (torques, commands)
    answer = probe.exchange(joint_state(q=Q, qd=None, stamp_ns=9_000_000_000))
    assert np.all(np.isfinite(answer[0].velocity))
    assert np.all(np.isfinite(answer[0].effort))


def test_running_node_harness_as_the_readme_shows():
    # The harness example of doc/python_api.md, with this suite's domain (node/conftest.py).
    from inverse_dynamics.testing import running_node
    from sensor_msgs.msg import JointState

    with running_node({'acceleration_source': 'zero'}, namespace=unique_namespace(),
                      params_file=str(CONFIG / 'seed_robot.yaml')) as run:
        state = JointState(name=list(JOINTS), position=Q.tolist(), velocity=QD.tolist())
        torques, commands = run.probe.connect(state)
        np.testing.assert_allclose(torques.effort, SEED_C_QD_PLUS_G, rtol=0, atol=1e-8)
        assert run.node.model.source == str(CONFIG / 'seed_robot.yaml')
        context = run.ros.context
    assert not context.ok()  # shut down when the block ends


def test_the_harness_says_why_the_node_never_answered():
    from inverse_dynamics.testing import running_node
    from sensor_msgs.msg import JointState

    with running_node(namespace=unique_namespace(),
                      params_file=str(CONFIG / 'seed_robot.yaml')) as run:
        state = JointState(name=['a', 'b', 'c', 'd', 'e', 'f'], position=Q.tolist(),
                           velocity=QD.tolist())
        with pytest.raises(AssertionError) as raised:
            run.probe.connect(state, timeout=1.0)
        with pytest.raises(AssertionError) as exchanged:
            run.probe.exchange(state, timeout=0.5)
    reason = ('it dropped every message (missing_joint): missing model joints: joint1, joint2, '
              'joint3, joint4, joint5, joint6; the message names: a, b, c, d, e, f')
    assert str(raised.value) == f'the node never answered: {reason}'
    assert str(exchanged.value) == f'no answer from the node within the timeout: {reason}'


def test_a_probe_of_another_process_reads_the_reason_from_the_diagnostics(make_node):
    node, probe = make_node(seed_parameters(diagnostics_period=0.1))  # no node given to it
    bad = joint_state()
    _without('joint6')(bad)
    with pytest.raises(AssertionError) as raised:
        probe.connect(bad, timeout=1.0)
    names = f'missing model joints: joint6; the message names: {", ".join(bad.name)}'
    assert re.fullmatch(
        r'the node never answered: its /diagnostics: messages_received (\d+), messages_published '
        rf'0, last_drop missing_joint: {names}; its latest warning: \d+ inputs dropped '
        rf'\(missing_joint \d+\), 0 outputs saturated in the last period; the last drop: {names}',
        str(raised.value)), str(raised.value)


def test_a_parameter_file_that_reaches_nothing_is_an_error_despite_overrides(ros, tmp_path):
    from inverse_dynamics.testing import start_node

    plain = tmp_path / 'plain.yaml'
    plain.write_text((CONFIG / 'planar_2r.yaml').read_text().replace('/**:', 'inverse_dynamics:'))
    expected = (r'plain\.yaml: no entry applies to node /left_arm/inverse_dynamics '
                r'\(top-level keys: inverse_dynamics\)')
    with pytest.raises(ConfigError, match=expected):
        start_node(ros, {'acceleration_source': 'zero'}, namespace='/left_arm',
                   params_file=str(plain))


def test_every_model_key_is_declared_and_can_be_set_live(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    declared = set(node._parameters)
    for joint in JOINTS:  # keys that seed_robot.yaml does not write
        for key in ('effort_limit', 'origin_rpy', 'inertia.ixx', 'inertia.ixy', 'com'):
            assert f'{joint}.{key}' in declared, f'{joint}.{key}'
    assert node.get_parameter('joint1.effort_limit').value == float('inf')
    changes = {'joint1.effort_limit': 5.0, 'joint3.origin_rpy': [0.0, 0.2, 0.0],
               'joint2.inertia.ixx': 0.02, 'joint5.com': [0.1, 0.1, -0.1]}
    results = node.set_parameters([Parameter(name, value=value)
                                   for name, value in changes.items()])
    assert all(result.successful for result in results), [r.reason for r in results]
    expected = inverse_dynamics(model_from_node_parameters(seed_parameters(**changes)), Q, QD,
                                np.zeros(6))
    expected[0] = min(expected[0], 5.0)
    assert_answer(probe.exchange(joint_state()), expected)


def _jittered_stream(probe, count, period_ns, jitter_ns, gap_every=0):
    """Publish the seed state with ramping velocities; return stamps, velocities, answers."""
    rng = np.random.default_rng(9)
    stamp, stamps, velocities, answers = 7_000_000_000, [], [], []
    for k in range(count):
        stamp += period_ns + int(rng.integers(-jitter_ns, jitter_ns + 1))
        if gap_every and k % gap_every == gap_every - 1:
            stamp += 50 * period_ns
        qd = QD + 0.01 * k
        message = joint_state(qd=qd, stamp_ns=stamp)
        answers.append(probe.connect(message) if k == 0 else probe.exchange(message))
        stamps.append(stamp)
        velocities.append(qd)
    return stamps, velocities, answers


def test_a_10_hz_source_with_jittered_stamps_is_differentiated(make_node):
    node, probe = make_node(SEED)
    stamps, velocities, answers = _jittered_stream(probe, 30, 100_000_000, 15_000_000)
    for k in range(2, 30):
        qdd = (velocities[k] - velocities[k - 1]) / ((stamps[k] - stamps[k - 1]) * 1e-9)
        assert np.abs(qdd).max() > 0.05
        assert_answer(answers[k], inverse_dynamics(SEED_MODEL, Q, velocities[k], qdd),
                      qd=velocities[k],
                      command=inverse_dynamics(SEED_MODEL, Q, velocities[k], 0 * qdd))
    assert dict(node.statistics.resets) == {'backwards': 0, 'repeated': 0, 'gap': 0}


@pytest.mark.parametrize('stream, reason', [
    # stalls of 0.5 s in a 100 Hz stream, every third message
    ({'period_ns': 10_000_000, 'jitter_ns': 1_000_000, 'gap_every': 3}, 'gap'),
    # a driver that leaves the stamps at zero
    ({'period_ns': 0, 'jitter_ns': 0}, 'repeated'),
])
def test_a_source_with_real_gaps_or_no_stamps_raises_warn(make_node, stream, reason):
    from diagnostic_msgs.msg import DiagnosticStatus

    node, probe = make_node(seed_parameters(diagnostics_period=3600.0))
    node.diagnostic_status()  # start a period now
    _jittered_stream(probe, 30, **stream)
    assert dict(node.statistics.resets)[reason] >= 9
    status = node.diagnostic_status()
    assert status.level == DiagnosticStatus.WARN
    assert status.message.startswith('differentiation restarted on ')
    assert 'check the header stamps' in status.message
    assert node.diagnostic_status().level == DiagnosticStatus.OK  # a quiet period is fine


def test_example_trajectory_controller_takes_position_and_effort():
    import yaml

    document = yaml.safe_load((CONFIG / 'joint_trajectory_controller.yaml').read_text())
    controllers = document['controller_manager']['ros__parameters']
    assert controllers['joint_trajectory_controller']['type'] == \
        'joint_trajectory_controller/JointTrajectoryController'
    controller = document['joint_trajectory_controller']['ros__parameters']
    assert controller['command_interfaces'] == ['position', 'effort']
    assert set(controller['joints']) == set(JOINTS)
