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
Velocities and accelerations by differentiation: the Differentiator alone, then the node.

Trajectory: q_i(t) = c_i + A_i sin(w_i t + p_i) sampled every dt = 1 ms. A backward difference
of the exact velocity is the acceleration half a sample late, so its error is at most
dt / 2 max|d3q/dt3| + dt^2 / 6 max|d4q/dt4| per joint, and the effort error at most
max ||M(q)||_inf times that. Differentiating positions twice lags a full sample in
acceleration (error <= dt max|d3q/dt3| + dt^2 max|d4q/dt4|) and half a sample in velocity
(error <= dt / 2 max|d2q/dt2|), which enters through d(C qd)/d(qd) <= 2 ||C||_inf.
"""

import math
from pathlib import Path

from inverse_dynamics import inverse_dynamics, load_model, load_parameters_file, mass_and_coriolis
from inverse_dynamics.node import Differentiator
import numpy as np
import pytest
from test_node import joint_state

pytestmark = pytest.mark.dds
CONFIG = Path(__file__).resolve().parents[1] / 'config'
SEED = load_parameters_file(CONFIG / 'seed_robot.yaml')
MODEL = load_model(CONFIG / 'seed_robot.yaml')
DT_NS = 1_000_000
DT = DT_NS * 1e-9
CENTRE = np.array([0.8, 0.5, 0.15, 1.5, -0.5, 0.2])
AMPLITUDE = np.array([0.3, 0.25, 0.05, 0.4, 0.3, 0.5])
OMEGA = 2.0 * math.pi * np.array([0.5, 0.7, 0.4, 0.9, 1.1, 0.6])
PHASE = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 2.5])
T0_NS = 50 * 10**9


def trajectory(t):
    """Return q, qd, qdd of the test trajectory at time t [s]."""
    angle = OMEGA * t + PHASE
    return (CENTRE + AMPLITUDE * np.sin(angle), AMPLITUDE * OMEGA * np.cos(angle),
            -AMPLITUDE * OMEGA**2 * np.sin(angle))


def stamps(count):
    return [T0_NS + k * DT_NS for k in range(count)]


def effort_bound(q, qd, qdd_error, qd_error=None):
    """Return per joint the largest effort error that the given per-joint errors can cause."""
    mass, coriolis = mass_and_coriolis(MODEL, q, qd)
    bound = np.abs(mass) @ qdd_error
    if qd_error is not None:
        bound += 2 * np.abs(coriolis) @ qd_error
    return 1.01 * bound + 1e-9


# The Differentiator alone ----------------------------------------------------------------------

def test_backward_differences_of_a_quadratic_are_exact():
    differentiator = Differentiator(2)
    acceleration = np.array([2.0, -3.0])
    velocity_zero = np.array([0.5, 1.0])
    for k in range(5):
        t = 0.1 + k * 0.01
        q = velocity_zero * t + acceleration * t * t / 2
        assert differentiator.step(int(round(t * 1e9))) is None
        qd = differentiator.velocity(q)
        ready = differentiator.velocity_ready
        qdd = differentiator.acceleration(qd, ready)
        if k == 0:
            np.testing.assert_array_equal(qd, 0.0)
        else:
            # The backward difference of a quadratic is its derivative at the midpoint.
            np.testing.assert_allclose(qd, velocity_zero + acceleration * (t - 0.005), atol=1e-9)
        if k < 2:
            np.testing.assert_array_equal(qdd, 0.0)  # zero until two velocities exist
        else:
            np.testing.assert_allclose(qdd, acceleration, atol=1e-6)
        differentiator.commit()


def test_uncommitted_sample_leaves_no_trace():
    differentiator = Differentiator(1)
    for stamp, velocity in ((1000, 0.0), (2000, 1.0)):
        differentiator.step(stamp)
        differentiator.acceleration(np.array([velocity]))
        differentiator.commit()
    differentiator.step(3000)
    differentiator.acceleration(np.array([1e9]))  # rejected later: not committed
    differentiator.step(4000)
    qdd = differentiator.acceleration(np.array([3.0]))
    np.testing.assert_allclose(qdd, [(3.0 - 1.0) / 2e-6])


def test_low_pass_follows_the_first_order_recursion():
    cutoff = 20.0
    differentiator = Differentiator(1, cutoff_hz=cutoff)
    time_constant = 1.0 / (2 * math.pi * cutoff)
    alpha = DT / (DT + time_constant)
    velocities = [0.0, 1.0, 1.0, 1.0, 4.0, 4.0]
    expected, filtered = [], None
    for k, velocity in enumerate(velocities):
        if k >= 1:
            raw = (velocity - velocities[k - 1]) / DT
            filtered = raw if filtered is None else filtered + alpha * (raw - filtered)
        expected.append(0.0 if filtered is None else filtered)
        differentiator.step(k * DT_NS)
        got = differentiator.acceleration(np.array([velocity]))[0]
        differentiator.commit()
        assert got == pytest.approx(expected[-1], rel=1e-12, abs=1e-12)


def test_low_pass_reduces_noise():
    raw_estimates, smooth_estimates = [], []
    for cutoff, estimates in ((0.0, raw_estimates), (10.0, smooth_estimates)):
        differentiator = Differentiator(1, cutoff_hz=cutoff)
        noise = np.random.default_rng(11).normal(0.0, 1e-3, 2000)
        for k in range(2000):
            differentiator.step(k * DT_NS)
            # Constant acceleration 2 rad/s^2 plus velocity noise.
            estimates.append(differentiator.acceleration(np.array([2.0 * k * DT + noise[k]]))[0])
            differentiator.commit()
    raw, smooth = np.array(raw_estimates[200:]), np.array(smooth_estimates[200:])
    assert abs(smooth.mean() - 2.0) < 0.1
    assert smooth.std() < raw.std() / 10


@pytest.mark.parametrize('stamp, reason', [(999, 'backwards'), (1000, 'repeated'),
                                           (1000 + 200_000_001, 'gap')])
def test_stamp_faults_restart(stamp, reason):
    differentiator = Differentiator(1, max_gap=0.2)
    for step_stamp, velocity in ((0, 0.0), (1000, 1.0)):
        differentiator.step(step_stamp)
        differentiator.acceleration(np.array([velocity]))
        differentiator.commit()
    assert differentiator.step(stamp) == reason
    np.testing.assert_array_equal(differentiator.acceleration(np.array([5.0])), 0.0)
    differentiator.commit()
    differentiator.step(stamp + 1000)
    np.testing.assert_allclose(differentiator.acceleration(np.array([6.0])), [1.0 / 1e-6])


def test_zero_max_gap_means_no_limit():
    differentiator = Differentiator(1, max_gap=0.0)
    differentiator.step(0)
    differentiator.acceleration(np.array([0.0]))
    differentiator.commit()
    assert differentiator.step(3600 * 10**9) is None
    np.testing.assert_allclose(differentiator.acceleration(np.array([3600.0])), [1.0])


# The node over DDS -------------------------------------------------------------------------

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
            baseline = node.reset_counts
        else:
            answers.append(probe.exchange(message))
    resets = {reason: count - baseline[reason] for reason, count in node.reset_counts.items()}
    return answers, samples, resets


def test_sinusoid_with_measured_velocity(make_node):
    node, probe = make_node(SEED)
    answers, samples, resets = _stream(node, probe, 300, with_velocity=True)
    q, qd, _ = samples[0]
    np.testing.assert_allclose(answers[0][0].effort, inverse_dynamics(MODEL, q, qd, 0 * q),
                               atol=1e-9)
    qdd_error = DT / 2 * AMPLITUDE * OMEGA**3 + DT**2 / 6 * AMPLITUDE * OMEGA**4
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
    qd_error = DT / 2 * AMPLITUDE * OMEGA**2 + DT**2 / 6 * AMPLITUDE * OMEGA**3
    qdd_error = DT * AMPLITUDE * OMEGA**3 + DT**2 * AMPLITUDE * OMEGA**4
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
            before = node.reset_counts
            torques, _ = probe.exchange(message)
            after = node.reset_counts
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
