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

"""The Differentiator alone: exactness, staging, the low-pass, stamp faults (no ROS)."""

import math

from inverse_dynamics.mathematics.differentiation import Differentiator
import numpy as np
import pytest
from sinusoid import DT, DT_NS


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


def test_infinite_max_gap_means_no_limit():
    differentiator = Differentiator(1, max_gap=math.inf)
    differentiator.step(0)
    differentiator.acceleration(np.array([0.0]))
    differentiator.commit()
    assert differentiator.step(3600 * 10**9) is None
    np.testing.assert_allclose(differentiator.acceleration(np.array([3600.0])), [1.0])


def _jittered_stamps(count, period_ns, jitter_ns, seed=5):
    rng = np.random.default_rng(seed)
    return np.cumsum(period_ns + rng.integers(-jitter_ns, jitter_ns + 1, count)) + 10**9


def test_automatic_gap_limit_differentiates_a_jittered_10_hz_source():
    # joint_state_publisher's 10 Hz with real stamps: steps just over and under 0.1 s.
    differentiator = Differentiator(1)
    resets = []
    for k, stamp in enumerate(_jittered_stamps(200, 100_000_000, 15_000_000)):
        resets.append(differentiator.step(int(stamp)))
        differentiator.acceleration(np.array([0.5 * k]))
        differentiator.commit()
    assert resets == [None] * 200
    assert 0.45 < differentiator.gap_limit < 0.55  # 5 median steps


def test_automatic_gap_limit_restarts_on_a_real_gap_and_follows_a_new_rate():
    differentiator = Differentiator(1)
    stamp, reasons = 0, []
    periods = [1_000_000] * 40 + [2_000_000_000] + [100_000_000] * 40  # 1 kHz, a stall, 10 Hz
    for period in periods:
        stamp += period
        reasons.append(differentiator.step(stamp))
        differentiator.acceleration(np.array([1.0]))
        differentiator.commit()
    assert reasons[:40] == [None] * 40
    assert reasons[40] == 'gap'  # 2 s after steps of 1 ms
    # The slower rate counts as gaps until it is the median, then differentiates.
    assert reasons[41] == 'gap'
    assert reasons[-20:] == [None] * 20
    assert differentiator.gap_limit == pytest.approx(0.5)


def test_no_automatic_limit_before_the_period_is_known():
    differentiator = Differentiator(1)
    for stamp in (0, 10**6, 10**10):  # two steps only: 1 ms, then 10 s
        assert differentiator.step(stamp) is None
        differentiator.acceleration(np.array([0.0]))
        differentiator.commit()
    assert differentiator.gap_limit is None


def test_a_fixed_gap_limit_wins_over_the_automatic_one():
    differentiator = Differentiator(1, max_gap=0.2)
    assert differentiator.gap_limit == pytest.approx(0.2)


def test_overflowing_differences_give_inf_without_a_numpy_warning():
    import warnings

    differentiator = Differentiator(1)
    differentiator.step(0)
    differentiator.velocity(np.array([1e308]))
    differentiator.commit()
    differentiator.step(1000)
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        velocity = differentiator.velocity(np.array([-1e308]))
    assert np.isinf(velocity[0])


def test_the_automatic_limit_takes_numpy_s_median():
    from inverse_dynamics.mathematics.differentiation import _median
    rng = np.random.default_rng(8)
    for size in range(1, 33):
        steps = rng.integers(9_000_000, 11_000_000, size).astype(float).tolist()
        assert _median(steps) == float(np.median(steps)), size
