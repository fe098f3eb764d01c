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
The momentum observer against a closed form, a numpy reference and its bad inputs (no ROS).

Closed form: the planar 2R arm of config/planar_2r.yaml (with drives added: armature and
friction) under a constant force F at its tip, whose external efforts are J^T F with the
textbook tip Jacobian. The arm is simulated with the package's own forward dynamics
(M qdd = tau - C qd - g - tau_f, M with the armature) by RK4 at a small step; the reference lag
is integrated with it. Numpy reference: the same recursion written with Pinocchio's M, C and g
and the friction's formula, on a random chain with drives and stamp faults.
"""

import math

from chains import pinocchio_model, random_chain
from inverse_dynamics import (
    inverse_dynamics, load_model, mass_matrix, model_from_parameters, model_to_parameters,
    MomentumObserver)
from inverse_dynamics.mathematics.model import flatten_parameters
import numpy as np
import pinocchio as pin
import pytest
from seed_case import CONFIG

LINK1, LINK2 = 1.0, 0.8  # [m] shoulder to elbow, elbow to the tip of config/planar_2r.yaml
FORCE = np.array([3.0, -2.0])  # [N] on the tip, in the base's x, y axes
HOME = np.array([0.3, -0.5])  # [rad]


def planar_2r(drives: bool = True):
    """Return config/planar_2r.yaml's arm, with armature and friction on both joints."""
    tree = model_to_parameters(load_model(CONFIG / 'planar_2r.yaml'))
    if drives:
        for name, armature, viscous, coulomb in (('shoulder', 0.05, 0.2, 0.3),
                                                 ('elbow', 0.03, 0.1, 0.2)):
            tree[name].update(armature=armature, friction={
                'viscous': viscous, 'coulomb': coulomb, 'smoothing_velocity': 0.5})
    return model_from_parameters(flatten_parameters(tree), 'planar_2r')


def tip_jacobian_2r(q):
    """Return the 2 x 2 linear Jacobian of the 2R tip in base axes (closed form)."""
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s12, c12 = math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
    return np.array([[-LINK1 * s1 - LINK2 * s12, -LINK2 * s12],
                     [LINK1 * c1 + LINK2 * c12, LINK2 * c12]])


def simulate(model, effort, force, gain, dt, duration):
    """
    Yield (t, q, qd, effort, lag, mean) along an RK4 simulation of the 2R under a tip force.

    ``lag`` is the continuous first-order lag of J^T F (lag' = K (J^T F - lag), lag(0) = 0),
    ``mean`` the exact mean of J^T F over the last step (None at the first sample).
    """
    zero = np.zeros(2)

    def external(t, q):
        return tip_jacobian_2r(q).T @ force(t)

    def derivative(t, x):
        q, qd, lag = x[:2], x[2:4], x[4:6]
        outside = external(t, q)
        qdd = np.linalg.solve(mass_matrix(model, q),
                              effort(t, q, qd) - inverse_dynamics(model, q, qd, zero) + outside)
        return np.concatenate([qd, qdd, gain * (outside - lag), outside])

    x = np.concatenate([HOME, zero, zero, zero])
    steps = int(round(duration / dt))
    integral = x[6:].copy()
    for k in range(steps + 1):
        t = k * dt
        q, qd = x[:2].copy(), x[2:4].copy()
        yield t, q, qd, effort(t, q, qd), x[4:6].copy(), (x[6:] - integral) / dt if k else None
        integral = x[6:].copy()
        k1 = derivative(t, x)
        k2 = derivative(t + dt / 2, x + dt / 2 * k1)
        k3 = derivative(t + dt / 2, x + dt / 2 * k2)
        k4 = derivative(t + dt, x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def test_a_held_arm_sees_a_force_step_decay_as_exp_of_minus_k_t_per_joint():
    model = planar_2r()
    gain = np.array([40.0, 90.0])
    dt = 1e-3
    onset = 0.05  # [s], a sample time: the force acts from it on
    from inverse_dynamics import gravity_vector

    def force(t):
        return FORCE if t >= onset - 1e-12 else np.zeros(2)

    def holding(t, q, qd):  # what holds the arm still: gravity, and the force once it acts
        return gravity_vector(model, q) - tip_jacobian_2r(q).T @ force(t)

    observer = MomentumObserver(model, gain)
    expected_final = tip_jacobian_2r(HOME).T @ FORCE
    checked = 0
    for t, q, qd, effort, _, _ in simulate(model, holding, force, gain, dt, onset + 25 / 40):
        r = observer.update(t, q, qd, effort)
        assert np.abs(qd).max() < 1e-12  # held: the dynamics keep it at rest
        if t < onset - 1e-12:
            np.testing.assert_array_equal(r, 0.0)
            continue
        if abs(t - onset) < 1e-12:
            # The trapezoidal rule takes half of an effort step into the interval it ends.
            np.testing.assert_allclose(r, -np.expm1(-gain * dt) / 2 * expected_final, rtol=1e-12)
            first = expected_final - r
        # Then what is left decays as exp(-K t), joint by joint.
        np.testing.assert_allclose(expected_final - r, first * np.exp(-gain * (t - onset)),
                                   rtol=0, atol=1e-12)
        checked += 1
    assert checked == 626
    # After 25 / K the estimate is J^T F itself.
    np.testing.assert_allclose(r, expected_final, rtol=0, atol=1e-9)


def test_a_moving_arm_under_a_tip_force_follows_the_first_order_lag_of_j_transpose_f():
    model = planar_2r()
    gain = np.array([80.0, 120.0])
    from inverse_dynamics import gravity_vector

    def effort(t, q, qd):  # a soft position loop and a slow wobble: the arm moves, ~0.1 rad/s
        return (gravity_vector(model, q) - tip_jacobian_2r(q).T @ FORCE + 4.0 * (HOME - q)
                + np.array([0.2 * math.sin(1.3 * t), 0.1 * math.cos(2.1 * t)]))

    worst = {}
    for dt in (1e-4, 5e-5):
        observer = MomentumObserver(model, gain)
        discrete = np.zeros(2)
        errors = {'discrete': 0.0, 'continuous': 0.0}
        speed = 0.0
        for t, q, qd, tau, lag, mean in simulate(model, effort, lambda t: FORCE, gain, dt,
                                                 0.27):
            r = observer.update(t, q, qd, tau)
            if mean is not None:  # the lag taken exactly over each step of its input's mean
                discrete = discrete - np.expm1(-gain * dt) * (mean - discrete)
            speed = max(speed, np.abs(qd).max())
            if t >= 20 / gain.min():
                errors['discrete'] = max(errors['discrete'], np.abs(r - discrete).max())
                errors['continuous'] = max(errors['continuous'], np.abs(r - lag).max())
        assert speed > 0.05  # it did move
        worst[dt] = errors
    # Against the lag of the sampled input the only error is the trapezoidal rule's (2.5e-10
    # at 20 kHz when measured); against the continuous lag it is second order in the step.
    assert worst[5e-5]['discrete'] <= 1e-9
    assert worst[5e-5]['continuous'] <= 1e-8
    for kind in ('discrete', 'continuous'):
        assert 3.5 < worst[1e-4][kind] / worst[5e-5][kind] < 4.5


def reference_observer(chain, armature, friction, gain, max_gap):
    """Return a step function of the observer written with Pinocchio's M, C, g and numpy."""
    data = chain.createData()
    state = {}

    def step(t, q, qd, effort):
        mass = pin.crba(chain, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T + np.diag(armature)
        coriolis = pin.computeCoriolisMatrix(chain, data, q, qd)
        weight = pin.computeGeneralizedGravity(chain, data, q)
        momentum = mass @ qd
        beta = effort - friction(qd) + coriolis.T @ qd - weight
        last = state.get('t')
        restart = last is not None and not 0.0 < t - last <= max_gap
        if last is None or restart:
            r = np.zeros(len(q))
        else:
            dt = t - last
            measured = (momentum - state['p']) / dt - (beta + state['beta']) / 2
            alpha = 1.0 - np.exp(-gain * dt)
            r = state['r'] + alpha * (measured - state['r'])
        state.update(t=t, p=momentum, beta=beta, r=r)
        return r, restart

    return step


@pytest.mark.parametrize('seed_value', range(6))
def test_the_observer_equals_a_numpy_reference_with_pinocchio_dynamics(seed_value):
    rng = np.random.default_rng(4100 + seed_value)
    rigid = random_chain(rng, dof=2 + seed_value % 6)
    tree = model_to_parameters(rigid)
    armature = rng.uniform(0.0, 0.2, rigid.dof)
    viscous = rng.uniform(0.0, 1.0, rigid.dof)
    coulomb = rng.uniform(0.0, 2.0, rigid.dof)
    for name, value, mu, nu in zip(rigid.joint_names, armature, viscous, coulomb):
        tree[name].update(armature=float(value), friction={
            'viscous': float(mu), 'coulomb': float(nu), 'smoothing_velocity': 0.05})
    model = model_from_parameters(flatten_parameters(tree), 'random')
    chain = pinocchio_model(rigid)
    gain = rng.uniform(5.0, 200.0, model.dof)
    max_gap = 0.01

    def friction(qd):
        return viscous * qd + coulomb * np.tanh(qd / 0.05)

    reference = reference_observer(chain, armature, friction, gain, max_gap)
    observer = MomentumObserver(model, gain, max_gap=max_gap)
    # 1 kHz with jitter, and a gap, a repeated stamp and one that goes backwards.
    times = np.cumsum(rng.uniform(0.8e-3, 1.2e-3, 400))
    times[150:] += 0.05
    times[260] = times[259]
    times[330] = times[329] - 0.002
    times = np.round(times, 9)
    faults = {150: 'gap', 260: 'repeated', 330: 'backwards'}
    frequencies = rng.uniform(0.5, 3.0, (3, model.dof))
    amplitudes = rng.uniform(0.2, 1.0, (3, model.dof))
    scale = 0.0
    for k, t in enumerate(times):
        q = (amplitudes * np.sin(frequencies * t)).sum(axis=0)
        qd = (amplitudes * frequencies * np.cos(frequencies * t)).sum(axis=0)
        effort = rng.normal(size=model.dof) * 5.0 + 20.0 * np.sin(3.0 * t)
        expected, restart = reference(t, q, qd, effort)
        r = observer.update(t, q, qd, effort)
        scale = max(scale, np.abs(expected).max())
        np.testing.assert_allclose(r, expected, rtol=1e-9, atol=1e-9 * max(1.0, scale))
        assert observer.restart == faults.get(k)
        assert restart == (k in faults)
    assert scale > 1.0


def test_reset_starts_over_and_a_new_gain_keeps_the_estimate():
    model = planar_2r(drives=False)
    observer = MomentumObserver(model, 50.0)
    q, qd = HOME, np.array([0.1, -0.2])
    for k in range(5):
        r = observer.update(k * 1e-3, q, qd, [1.0, 2.0])
    assert np.abs(r).max() > 0.0
    observer.gain = [10.0, 20.0]
    np.testing.assert_array_equal(observer.gain, [10.0, 20.0])
    np.testing.assert_array_equal(observer.external_torques, r)  # kept
    observer.reset()
    assert not observer.started
    np.testing.assert_array_equal(observer.update(1.0, q, qd, [1.0, 2.0]), [0.0, 0.0])
    assert observer.restart is None  # a start, not a fault
    assert np.abs(observer.update(1.001, q, qd, [1.0, 2.0])).max() > 0.0


def test_the_automatic_gap_limit_follows_the_sample_rate():
    model = planar_2r(drives=False)
    observer = MomentumObserver(model, 50.0)
    q = qd = np.zeros(2)
    t = 0.0
    for _ in range(10):
        observer.update(t, q, qd, [0.1, 0.1])
        assert observer.restart is None
        t += 0.01
    assert observer.max_gap == pytest.approx(0.05)
    observer.update(t + 0.06, q, qd, [0.1, 0.1])
    assert observer.restart == 'gap'
    observer.max_gap = math.inf
    observer.update(t + 10.0, q, qd, [0.1, 0.1])
    assert observer.restart is None


def test_an_overflowing_sample_is_refused_and_leaves_no_trace():
    model = planar_2r(drives=False)
    observer = MomentumObserver(model, 50.0)
    q, qd = HOME, np.zeros(2)
    observer.update(0.0, q, qd, [0.0, 0.0])
    before = observer.update(0.001, q, qd, [1.0, 0.0]).copy()
    with pytest.raises(ValueError, match='overflowed at t = 0.002'):
        observer.update(0.002, q, [1e300, 1e300], [1.0, 0.0])
    np.testing.assert_array_equal(observer.external_torques, before)
    assert np.isfinite(observer.update(0.002, q, qd, [1.0, 0.0])).all()
    assert observer.restart is None


@pytest.mark.parametrize('arguments, message', [
    ({'gain': 0.0}, r'gain: must be finite and > 0 \[1/s\], got 0.0'),
    ({'gain': -5}, r'gain: must be finite and > 0 \[1/s\], got -5.0'),
    ({'gain': math.nan}, r'gain: must be finite and > 0 \[1/s\], got nan'),
    ({'gain': math.inf}, r'gain: must be finite and > 0 \[1/s\], got inf'),
    ({'gain': 'fast'}, r"gain: must be a number \[1/s\], got 'fast'"),
    ({'gain': True}, r'gain: must be a number \[1/s\], got True'),
    ({'gain': [1.0, 2.0, 3.0]}, r'gain: expected a number or 2 numbers \(joints shoulder, '
                                r'elbow\), got \[1.0, 2.0, 3.0\]'),
    ({'gain': [[1.0, 2.0]]}, r'gain: expected a number or 2 numbers'),
    ({'gain': [1.0, None]}, r'gain: must be a number \[1/s\], got None'),
    ({'gain': 10.0, 'max_gap': -1.0}, r'max_gap: must be a number >= 0 \[s\] \(0: automatic\), '
                                      r'got -1.0'),
    ({'gain': 10.0, 'max_gap': math.nan}, r'max_gap: must be a number >= 0'),
    ({'gain': 10.0, 'max_gap': '1'}, r'max_gap: must be a number >= 0 \[s\] \(0: automatic\), '
                                     r"got '1'"),
])
def test_bad_observer_settings_are_refused(arguments, message):
    with pytest.raises(ValueError, match=message):
        MomentumObserver(planar_2r(drives=False), **arguments)


@pytest.mark.parametrize('sample, message', [
    ((math.nan, [0, 0], [0, 0], [0, 0]), r't: must be a finite number \[s\], got nan'),
    (('now', [0, 0], [0, 0], [0, 0]), r"t: must be a finite number \[s\], got 'now'"),
    ((None, [0, 0], [0, 0], [0, 0]), r't: must be a finite number \[s\], got None'),
    ((0.0, [0], [0, 0], [0, 0]), r'q: expected 2 values for joints shoulder, elbow, got shape '
                                 r'\(1,\)'),
    ((0.0, [0, 0], [0, math.nan], [0, 0]), r'qd: values must be finite, got \[0.0, nan\]'),
    ((0.0, [0, 0], [0, 0], [math.inf, 0]), r'effort: values must be finite, got \[inf, 0.0\]'),
    ((0.0, [0, 0], [0, 0], [0, 0, 0]), r'effort: expected 2 values for joints shoulder, elbow, '
                                       r'got shape \(3,\)'),
    ((0.0, [0, 0], [0, 0], ['a', 0]), r"effort: expected 2 numbers, got \['a', 0\]"),
    ((0.0, [[0, 0]], [0, 0], [0, 0]), r'q: expected 2 values for joints shoulder, elbow, got '
                                      r'shape \(1, 2\)'),
])
def test_bad_samples_are_refused_and_leave_no_trace(sample, message):
    observer = MomentumObserver(planar_2r(drives=False), 10.0)
    with pytest.raises(ValueError, match=message):
        observer.update(*sample)
    assert not observer.started


def test_a_collision_lasts_from_the_first_sample_over_until_all_were_within_for_the_hold():
    from inverse_dynamics.mathematics.observer import CollisionDetector

    detector = CollisionDetector(('a', 'b', 'c'), [2.0, 0.0, 5.0], hold=0.003)
    # (time [ms], r, expected change, expected active)
    samples = [
        (0, [1.9, 100.0, 4.9], None, False),      # b never triggers (threshold 0)
        (1, [-2.5, 0.0, 6.0], 'started', True),   # both over, a farther: 1.25 x (c 1.2 x)
        (2, [0.0, 0.0, 9.0], None, True),         # the peak: c at 1.8 x its threshold
        (3, [0.0, 0.0, 0.0], None, True),         # within: the hold starts
        (5, [1.0, 0.0, 1.0], None, True),         # 2 ms within
        (6, [1.0, 0.0, 1.0], 'ended', False),     # 3 ms within: over
        (7, [0.0, 0.0, -5.5], 'started', True),   # a second one
        (8, [0.0, 0.0, 0.0], None, True),
        (7, [0.0, 0.0, 0.0], None, True),         # time went back: the hold starts again
        (9, [0.0, 0.0, 0.0], None, True),
        (10, [0.0, 0.0, 0.0], 'ended', False),
    ]
    for milliseconds, torques, change, active in samples:
        assert detector.update(milliseconds * 1_000_000, np.array(torques)) == change
        assert detector.active is active
        assert detector.largest == max(abs(value) for value in torques)
        if milliseconds == 6:
            first = detector.current
            assert (first.joint, first.value, first.threshold) == ('a', -2.5, 2.0)
            assert first.time == 0.001
            assert (first.peak_joint, first.peak_value, first.end) == ('c', 9.0, 0.006)
    assert detector.collisions == 2
    assert detector.current.joint == 'c' and detector.current.value == -5.5
    detector.configure([0.0, 0.0, 0.0], 0.0)
    assert detector.update(11_000_000, np.array([1e9, 1e9, 1e9])) is None  # nothing triggers


@pytest.mark.parametrize('thresholds, hold, message', [
    ([1.0, 2.0], 0.1, r'collision thresholds: expected 3 finite numbers >= 0, got \[1.0, 2.0\]'),
    ([1.0, -2.0, 0.0], 0.1, r'collision thresholds: expected 3 finite numbers >= 0'),
    ([1.0, math.nan, 0.0], 0.1, r'collision thresholds: expected 3 finite numbers >= 0'),
    ([1.0, 1.0, 1.0], -0.1, r'collision hold: must be a finite number >= 0 \[s\], got -0.1'),
    ([1.0, 1.0, 1.0], math.inf, r'collision hold: must be a finite number >= 0 \[s\], got inf'),
    ([1.0, 1.0, 1.0], '1', r"collision hold: must be a finite number >= 0 \[s\], got '1'"),
])
def test_bad_collision_settings_are_refused(thresholds, hold, message):
    from inverse_dynamics.mathematics.observer import CollisionDetector

    with pytest.raises(ValueError, match=message):
        CollisionDetector(('a', 'b', 'c'), thresholds, hold)
