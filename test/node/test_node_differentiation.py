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

"""The node's differentiation over DDS, against the sinusoid's bounds (see test/sinusoid.py)."""

import math

from inverse_dynamics import inverse_dynamics
from node_support import joint_state, SEED
import numpy as np
import pytest
from sinusoid import (
    DT, effort_bound, MODEL, QD_ERROR_DIFFERENTIATED, QDD_ERROR_DIFFERENTIATED,
    QDD_ERROR_MEASURED_VELOCITY, stamps, T0_NS, trajectory)

pytestmark = pytest.mark.dds


def _stream(node, probe, count, with_velocity):
    """Return the answers, the exact samples, and the node's resets after the stream's start."""
    answers, samples = [], []
    for k, stamp in enumerate(stamps(count)):
        q, qd, qdd = trajectory((stamp - T0_NS) * 1e-9)
        samples.append((q, qd, qdd))
        message = joint_state(q=q, qd=qd if with_velocity else None, stamp_ns=stamp)
        if k == 0:
            # connect() may resend the first message (a repeated stamp, counted as a reset)
            answers.append(probe.connect(message))
            baseline = dict(node.statistics.resets)
        else:
            answers.append(probe.exchange(message))
    resets = {reason: count - baseline[reason]
              for reason, count in node.statistics.resets.items()}
    return answers, samples, resets


def test_sinusoid_with_measured_velocity(make_node):
    node, probe = make_node(SEED)
    answers, samples, resets = _stream(node, probe, 300, with_velocity=True)
    q, qd, _ = samples[0]
    np.testing.assert_allclose(answers[0][0].effort, inverse_dynamics(MODEL, q, qd, 0 * q),
                               atol=1e-9)
    qdd_error = QDD_ERROR_MEASURED_VELOCITY
    worst = 0.0
    for (torques, _), (q, qd, qdd) in zip(answers[2:], samples[2:]):
        tolerance = effort_bound(q, qd, qdd_error)
        error = np.abs(np.array(torques.effort) - inverse_dynamics(MODEL, q, qd, qdd))
        assert np.all(error <= tolerance), (error, tolerance)
        # The bound is tight enough to mean something: qdd itself moves tau far more.
        worst = max(worst, np.max(np.abs(inverse_dynamics(MODEL, q, qd, qdd)
                                         - inverse_dynamics(MODEL, q, qd, 0 * q)) / tolerance))
    assert worst > 20
    assert sum(resets.values()) == 0


def test_sinusoid_with_differentiated_velocity(make_node):
    node, probe = make_node(dict(SEED, velocity_source='differentiate'))
    answers, samples, resets = _stream(node, probe, 300, with_velocity=False)
    np.testing.assert_array_equal(answers[0][0].velocity, 0.0)
    q0, qd0, _ = samples[0]
    np.testing.assert_allclose(answers[0][0].effort, inverse_dynamics(MODEL, q0, 0 * q0, 0 * q0),
                               atol=1e-9)
    qd_error = QD_ERROR_DIFFERENTIATED
    qdd_error = QDD_ERROR_DIFFERENTIATED
    for (torques, _), (q, qd, qdd) in zip(answers[3:], samples[3:]):
        assert np.all(np.abs(np.array(torques.velocity) - qd) <= 1.01 * qd_error + 1e-12)
        error = np.abs(np.array(torques.effort) - inverse_dynamics(MODEL, q, qd, qdd))
        assert np.all(error <= effort_bound(q, qd, qdd_error, qd_error))


def test_low_pass_parameter_is_applied(make_node):
    cutoff = 30.0
    node, probe = make_node(dict(SEED, acceleration_filter_hz=cutoff))
    alpha = DT / (DT + 1.0 / (2 * math.pi * cutoff))
    velocities = [np.full(6, value) for value in (0.0, 0.002, 0.004, 0.010)]
    q = np.array([0.8, 0.5, 0.15, 1.5, -0.5, 0.2])
    filtered = None
    for k, (stamp, qd) in enumerate(zip(stamps(4), velocities)):
        message = joint_state(q=q, qd=qd, stamp_ns=stamp)
        torques, _ = probe.connect(message) if k == 0 else probe.exchange(message)
        if k >= 1:
            raw = (qd - velocities[k - 1]) / DT
            filtered = raw if filtered is None else filtered + alpha * (raw - filtered)
        qdd = 0 * q if filtered is None else filtered
        np.testing.assert_allclose(torques.effort, inverse_dynamics(MODEL, q, qd, qdd),
                                   rtol=0, atol=1e-9)


def test_stamp_faults_restart_differentiation(make_node):
    node, probe = make_node(dict(SEED, max_stamp_gap=0.1))
    q = np.array([0.8, 0.5, 0.15, 1.5, -0.5, 0.2])
    sequence = [
        # (stamp [ns], velocity, reset reason, stamp that qdd differences against)
        (T0_NS, 0.0, None, None),
        (T0_NS + 1_000_000, 0.001, None, T0_NS),
        (T0_NS + 500_000, 0.003, 'backwards', None),
        (T0_NS + 1_500_000, 0.004, None, T0_NS + 500_000),
        (T0_NS + 1_500_000, 0.009, 'repeated', None),
        (T0_NS + 201_500_000, 0.010, 'gap', None),
        (T0_NS + 202_500_000, 0.012, None, T0_NS + 201_500_000),
    ]
    previous = {}
    for k, (stamp, value, reason, against) in enumerate(sequence):
        qd = np.full(6, value)
        message = joint_state(q=q, qd=qd, stamp_ns=stamp)
        if k == 0:
            # connect() may resend it: repeated stamps that are not part of the sequence
            torques, _ = probe.connect(message)
        else:
            before = dict(node.statistics.resets)
            torques, _ = probe.exchange(message)
            after = dict(node.statistics.resets)
            if reason is None:
                assert after == before
            else:
                assert after[reason] == before[reason] + 1
        if against is None:
            qdd = np.zeros(6)
        else:
            qdd = (qd - previous[against]) / ((stamp - against) * 1e-9)
        previous[stamp] = qd
        np.testing.assert_allclose(torques.effort, inverse_dynamics(MODEL, q, qd, qdd),
                                   rtol=0, atol=1e-9)
