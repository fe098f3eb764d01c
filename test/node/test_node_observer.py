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
The node's external-torque observer over real DDS: against the core, collisions, reset, input.

The efforts come from a recording (a CSV written and read back by the package): the seed arm
along the differentiation tests' sinusoid, its efforts the model's inverse dynamics minus the
effort of a push on the last link between 0.1 s and 0.2 s, so that the estimate is J^T F
there and ~0 elsewhere.
"""

import math
import threading
import time

from inverse_dynamics import (
    inverse_dynamics, MomentumObserver, read_recording, wrench_efforts, write_csv)
from inverse_dynamics.testing import TIMEOUT, wait_for
from node_support import joint_state, JOINTS, RosoutLines, SEED_MODEL, seed_parameters
import numpy as np
import pytest
from sinusoid import trajectory

pytestmark = pytest.mark.dds

PUSH = np.array([0.0, 0.0, -30.0, 0.5, 0.0, 0.0])  # [N, N m] on the last link, its axes
PUSH_START, PUSH_END = 0.1, 0.2  # [s]
STEP = 0.002  # [s]
SAMPLES = 150
T0 = 50.0  # [s] of the first stamp


class Listener:
    """Keep every external_torques, external_wrench and collision message of a namespace."""

    def __init__(self, ros, namespace):
        from geometry_msgs.msg import WrenchStamped
        from rclpy.node import Node
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Bool
        from std_srvs.srv import Trigger

        self.ros = ros
        self.node = Node('listener', namespace=namespace, context=ros.context,
                         start_parameter_services=False)
        self.lock = threading.Lock()
        self.external, self.wrenches, self.collisions = [], [], []
        reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        for kind, topic, store, qos in ((JointState, 'external_torques', self.external, reliable),
                                        (WrenchStamped, 'external_wrench', self.wrenches,
                                         reliable),
                                        (Bool, 'collision', self.collisions, latched)):
            self.node.create_subscription(kind, topic, self._keep(store), qos)
        self.reset_client = self.node.create_client(Trigger, f'{namespace}/inverse_dynamics/'
                                                             'reset_observer')
        ros.add(self.node)

    def _keep(self, store):
        def callback(message):
            with self.lock:
                store.append(message)
        return callback

    def count(self, store):
        with self.lock:
            return len(store)

    def wait_count(self, store, count):
        assert wait_for(lambda: self.count(store) >= count), \
            f'{self.count(store)} of {count} messages arrived'

    def reset(self):
        from std_srvs.srv import Trigger

        assert self.reset_client.wait_for_service(TIMEOUT)
        future = self.reset_client.call_async(Trigger.Request())
        assert wait_for(future.done)
        return future.result()

    def destroy(self):
        self.ros.remove(self.node)


@pytest.fixture
def observed(make_node, ros):
    """Yield a factory of (node, probe, listener) with the observer on (overrides on top)."""
    listeners = []

    def factory(**changes):
        parameters = seed_parameters(external_torques=True, acceleration_source='zero',
                                     **changes)
        node, probe = make_node(parameters)
        listener = Listener(ros, node.get_namespace())
        listeners.append(listener)
        return node, probe, listener

    yield factory
    for listener in listeners:
        listener.destroy()


def push_recording(path):
    """Write the pushed seed arm's recording (CSV) and read it back as a Recording."""
    time = T0 + STEP * np.arange(SAMPLES)
    columns = {}
    positions, velocities, efforts = [], [], []
    for t in time:
        q, qd, qdd = trajectory(t - T0)
        effort = inverse_dynamics(SEED_MODEL, q, qd, qdd)
        if PUSH_START <= t - T0 < PUSH_END:
            # The environment pushes the link with PUSH: the joints exert J^T PUSH less.
            effort = effort - wrench_efforts(SEED_MODEL, q, PUSH, 'tip')
        positions.append(q)
        velocities.append(qd)
        efforts.append(effort)
    for kind, values in (('position', positions), ('velocity', velocities),
                         ('effort', efforts)):
        for index, name in enumerate(JOINTS):
            columns[f'{kind}.{name}'] = np.array(values)[:, index]
    write_csv(path, time, columns)
    return read_recording(path, JOINTS)


def message_of(recording, k, effort=True):
    message = joint_state(q=recording.position[k], qd=recording.velocity[k],
                          stamp_ns=int(recording.stamps_ns[k]))
    if effort:
        by_name = dict(zip(JOINTS, recording.effort[k]))
        message.effort = [float(by_name.get(name, 7.0)) for name in message.name]
    return message


def test_external_torques_equal_the_core_observer_on_a_recording(observed, tmp_path):
    recording = push_recording(tmp_path / 'push.csv')
    node, probe, listener = observed(observer_gain=80.0, wrench_frame='joint6')
    probe.connect(message_of(recording, 0))
    start = listener.count(listener.external)
    for k in range(1, SAMPLES):
        probe.exchange(message_of(recording, k))
    listener.wait_count(listener.external, start + SAMPLES - 1)
    core = MomentumObserver(SEED_MODEL, 80.0)
    core.update(recording.time[0], recording.position[0], recording.velocity[0],
                recording.effort[0])
    with listener.lock:
        answers = listener.external[start:start + SAMPLES - 1]
        wrenches = listener.wrenches[start:start + SAMPLES - 1]
    for k, answer, wrench in zip(range(1, SAMPLES), answers, wrenches):
        expected = core.update(int(recording.stamps_ns[k]) * 1e-9, recording.position[k],
                               recording.velocity[k], recording.effort[k])
        assert tuple(answer.name) == JOINTS
        assert answer.header.stamp.sec * 10**9 + answer.header.stamp.nanosec == \
            recording.stamps_ns[k]
        np.testing.assert_allclose(answer.effort, expected, rtol=0, atol=1e-9)
        assert wrench.header.frame_id == 'joint6'
    # And 90 ms (7 time constants) into the push the estimate is its J^T F, to the lag.
    k = SAMPLES // 2 + 20
    expected_push = wrench_efforts(SEED_MODEL, recording.position[k], PUSH, 'tip')
    assert np.abs(expected_push).max() > 1.0
    np.testing.assert_allclose(answers[k - 1].effort, expected_push, rtol=0,
                               atol=0.02 * np.abs(expected_push).max())
    assert node.statistics.estimates >= SAMPLES - 1
    assert sum(node.statistics.observer_skips.values()) == 0


def test_collision_toggles_on_the_first_sample_over_and_holds(observed, tmp_path):
    recording = push_recording(tmp_path / 'push.csv')
    q = recording.position[SAMPLES // 2]
    expected_push = np.abs(wrench_efforts(SEED_MODEL, q, PUSH, 'tip'))
    joint = int(np.argmax(expected_push))
    threshold = 0.5 * expected_push[joint]
    node, probe, listener = observed(
        observer_gain=100.0, collision_hold=0.03,
        # one diagnostics period for the whole run: its largest |r| is the push's, however
        # slowly a loaded machine goes through the samples
        diagnostics_period=3600.0,
        **{f'{JOINTS[joint]}.collision_threshold': float(threshold)})
    log = RosoutLines(probe, node)
    listener.wait_count(listener.collisions, 1)  # false when the observer starts
    assert listener.collisions[-1].data is False
    probe.connect(message_of(recording, 0))
    core = MomentumObserver(SEED_MODEL, 100.0)
    core.update(recording.time[0], recording.position[0], recording.velocity[0],
                recording.effort[0])
    expected, below_since, over, first = False, None, 0, None
    for k in range(1, SAMPLES):
        t = recording.time[k]
        r = core.update(int(recording.stamps_ns[k]) * 1e-9, recording.position[k],
                        recording.velocity[k], recording.effort[k])
        # The rule: true from the first sample over, until all were below for the hold.
        if abs(r[joint]) > threshold:
            if first is None:
                first = (t, r[joint])
            expected, below_since, over = True, None, over + 1
        elif expected:
            below_since = t if below_since is None else below_since
            expected = t - below_since < 0.03 - 1e-9
        probe.exchange(message_of(recording, k))
        assert wait_for(lambda: listener.collisions[-1].data == expected), \
            f'collision should be {expected} at sample {k}'
    assert 0 < over < SAMPLES - 1
    with listener.lock:
        toggles = [message.data for message in listener.collisions]
    assert toggles == [False, True, False]
    # Logged once, when it started: the joint, its external effort and the sample's time.
    assert wait_for(lambda: log.containing('collision: '))
    time.sleep(0.5)  # any second line would be on its way by now
    lines = log.containing('collision: ')
    assert lines == [(30, f'collision: {JOINTS[joint]} at {first[1]:.4g} (threshold '
                          f'{threshold:g}) at t = {first[0]:.6f} s')], lines
    assert node.statistics.observer_skips == dict.fromkeys(node.statistics.observer_skips, 0)
    status = {item.key: item.value for item in node.diagnostic_status().values}
    assert status['collisions'] == '1'
    assert status['collision'] == 'false'
    assert status['last_collision'].startswith(f'{JOINTS[joint]} at ')
    assert float(status['external_torques.largest_abs']) > threshold


def test_reset_starts_the_observer_over_and_ends_a_collision(observed, tmp_path):
    recording = push_recording(tmp_path / 'push.csv')
    node, probe, listener = observed(observer_gain=100.0, collision_hold=10.0,
                                     **{f'{name}.collision_threshold': 0.5 for name in JOINTS})
    probe.connect(message_of(recording, 0))
    for k in range(1, SAMPLES // 2 + 30):
        probe.exchange(message_of(recording, k))
    assert wait_for(lambda: listener.collisions and listener.collisions[-1].data is True)
    answer = listener.reset()
    assert answer.success and 'starts over' in answer.message
    assert wait_for(lambda: listener.collisions[-1].data is False)
    count = listener.count(listener.external)
    probe.exchange(message_of(recording, SAMPLES // 2 + 30))
    listener.wait_count(listener.external, count + 1)
    np.testing.assert_array_equal(listener.external[-1].effort, 0.0)  # a fresh start
    # With the observer off, the service says so.
    from rclpy.parameter import Parameter

    assert node.set_parameters([Parameter('external_torques', value=False)])[0].successful
    answer = listener.reset()
    assert not answer.success and answer.message == 'external_torques is false: no observer runs'


def test_a_new_threshold_keeps_the_estimate_and_a_new_payload_restarts_it(observed, tmp_path):
    from rclpy.parameter import Parameter

    recording = push_recording(tmp_path / 'push.csv')
    node, probe, listener = observed(observer_gain=100.0)
    probe.connect(message_of(recording, 0))
    for k in range(1, 80):
        probe.exchange(message_of(recording, k))
    listener.wait_count(listener.external, 79)
    observer = node._observer_step.observer
    for name, value in (('joint2.collision_threshold', 3.0), ('observer_gain', 60.0),
                        ('collision_hold', 0.5)):
        assert node.set_parameters([Parameter(name, value=value)])[0].successful
        assert node._observer_step.observer is observer
    np.testing.assert_array_equal(observer.gain, 60.0)
    assert node._observer_step.detector.thresholds[1] == 3.0
    assert node.set_parameters([Parameter('payload.mass', value=0.5)])[0].successful
    assert node._observer_step.observer is not observer
    bad = node.set_parameters([Parameter('wrench_frame', value='tool0')])[0]
    assert not bad.successful and "wrench_frame: 'tool0' is not a frame" in bad.reason
    bad = node.set_parameters([Parameter('joint3.collision_threshold', value=-1.0)])[0]
    assert not bad.successful and 'joint3.collision_threshold: must be >= 0' in bad.reason


def _bad_efforts(message):
    message.effort = [math.nan] * len(message.name)


def _short_efforts(message):
    message.effort = [1.0, 2.0]


def _no_efforts(message):
    message.effort = []


def _huge_efforts(message):
    message.effort = [1.7e308] * len(message.name)


@pytest.mark.parametrize('change, reason, taken', [
    (_no_efforts, 'missing_effort', 0),
    (_bad_efforts, 'non_finite_effort', 0),
    (_short_efforts, 'effort_length', 0),
    # The first such message gives a finite (absurd) estimate, the second would overflow.
    (_huge_efforts, 'non_finite_estimate', 1),
], ids=['no efforts', 'NaN efforts', 'efforts of another length', 'overflowing efforts'])
def test_bad_efforts_still_give_tau_and_never_a_non_finite_estimate(observed, tmp_path, change,
                                                                    reason, taken):
    recording = push_recording(tmp_path / 'push.csv')
    node, probe, listener = observed()
    probe.connect(message_of(recording, 0))
    probe.exchange(message_of(recording, 1))
    listener.wait_count(listener.external, 2)
    count = listener.count(listener.external) + taken
    for k in range(2, 4 + taken):
        message = message_of(recording, k)
        change(message)
        torques, _ = probe.exchange(message)
        np.testing.assert_allclose(torques.effort, inverse_dynamics(
            SEED_MODEL, recording.position[k], recording.velocity[k], np.zeros(6)), rtol=0,
            atol=1e-9)
    assert node.statistics.observer_skips[reason] == 2
    # The next good message goes on from the last good one.
    probe.exchange(message_of(recording, 4 + taken))
    listener.wait_count(listener.external, count + 1)
    with listener.lock:
        assert all(np.isfinite(m.effort).all() for m in listener.external)
        assert all(np.isfinite([m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                                m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]).all()
                   for m in listener.wrenches)
    assert listener.count(listener.external) == count + 1
    status = {item.key: item.value for item in node.diagnostic_status().values}
    assert status[f'external_torques.skipped.{reason}'] == '2'


def test_the_observer_is_off_by_default_and_switches_on_live(make_node, ros):
    from rclpy.parameter import Parameter

    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    listener = Listener(ros, node.get_namespace())
    try:
        message = joint_state()
        message.effort = [1.0] * len(message.name)
        probe.connect(message)
        assert listener.count(listener.external) == 0
        assert node.set_parameters([Parameter('external_torques', value=True)])[0].successful
        listener.wait_count(listener.collisions, 1)
        probe.exchange(joint_state(stamp_ns=1_001_000_000))  # no efforts: skipped
        message = joint_state(stamp_ns=1_002_000_000)
        message.effort = [1.0] * len(message.name)
        probe.exchange(message)
        listener.wait_count(listener.external, 1)
        assert node.statistics.observer_skips['missing_effort'] == 1
    finally:
        listener.destroy()
