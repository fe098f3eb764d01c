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
Identification: base parameters against the closed form, the fit against a known robot.

The robots: config/planar_2r.yaml (its closed form is in the file) and
config/seed_robot_rigid.yaml with perturbed masses, centres of mass and inertias and added
drives as the "true" robot, its shipped values as the prior.
"""

import math
from pathlib import Path

from inverse_dynamics import (
    inverse_dynamics_batch, load_model, model_from_parameters, model_to_parameters)
from inverse_dynamics.mathematics.model import ConfigError
from inverse_dynamics.mathematics.regressor import (
    model_from_parameter_vector, model_to_parameter_vector, parameter_count,
    torque_regressor_batch)
from inverse_dynamics.offline.excitation import (
    default_limits, excitation_trajectory, fourier_trajectory, LIMIT_MARGIN)
from inverse_dynamics.offline.identification import (
    base_parameters, format_combination, free_mask, GROUPS, identify, is_physical, parse_groups,
    physical_link, pseudo_inertia, regression_data, rms_errors)
import numpy as np
import pytest

CONFIG = Path(__file__).resolve().parents[2] / 'config'
SIGMA = 0.05  # [N m | N] the effort noise of the synthetic recordings


def perturbed(model, rng, spread=0.3):
    """Return ``model`` with masses, CoMs and inertias scaled by 1 +- spread, drives added."""
    tree = model_to_parameters(model)
    for name in model.joint_names:
        entry = tree[name]
        entry['mass'] *= rng.uniform(1 - spread, 1 + spread)
        entry['com'] = [value * rng.uniform(1 - spread, 1 + spread) for value in entry['com']]
        entry['inertia'] = {key: value * rng.uniform(1 - spread, 1 + spread)
                            for key, value in entry['inertia'].items()}
        entry['armature'] = float(rng.uniform(0.005, 0.05))
        entry['friction'] = {'viscous': float(rng.uniform(0.05, 0.5)),
                             'coulomb': float(rng.uniform(0.05, 0.5))}
    return model_from_parameters(tree, 'true robot')


def recording(model, excitation, rng, sigma=SIGMA):
    """Return q, qd, qdd of an excitation and the model's efforts with Gaussian noise."""
    states = (excitation.position, excitation.velocity, excitation.acceleration)
    tau = inverse_dynamics_batch(model, *states)
    return (*states, tau + rng.normal(scale=sigma, size=tau.shape))


@pytest.fixture(scope='module')
def seed_identification():
    prior = load_model(CONFIG / 'seed_robot_rigid.yaml')
    rng = np.random.default_rng(2024)
    true = perturbed(prior, rng)
    excitation = excitation_trajectory(prior, 60.0, 100.0, default_limits(prior),
                                       evaluations=100)
    samples = recording(true, excitation, rng)
    split = int(0.8 * len(excitation.time))
    fitting = [values[:split] for values in samples]
    held_out = [values[split:] for values in samples]
    result = identify(prior, regression_data(prior, *fitting))
    return prior, true, result, fitting, held_out


def test_the_identified_robot_predicts_held_out_efforts_to_the_noise_level(
        seed_identification):
    prior, true, result, fitting, held_out = seed_identification
    identified = rms_errors(result.model, *held_out)
    before = rms_errors(prior, *held_out)
    print('held-out RMS / sigma, identified:', np.round(identified / SIGMA, 3).tolist())
    print('held-out RMS / sigma, prior:', np.round(before / SIGMA, 3).tolist())
    assert np.all(identified <= 1.1 * SIGMA)
    assert np.all(before > 2.0 * SIGMA) and before.max() > 20.0 * SIGMA
    # the noise the fit estimated is the noise that was added
    np.testing.assert_allclose(result.noise, SIGMA, rtol=0.05)


def test_the_identified_robot_is_physical_and_keeps_the_priors_kinematics(
        seed_identification):
    prior, _, result, _, _ = seed_identification
    assert is_physical(result.parameters, prior) is None
    for new, old in zip(result.model.joints, prior.joints):
        assert new.mass > 0.0
        assert np.linalg.eigvalsh(new.inertia).min() >= 0.0
        assert min(new.armature, new.viscous_friction, new.coulomb_friction) >= 0.0
        np.testing.assert_array_equal(new.origin_xyz, old.origin_xyz)
        np.testing.assert_array_equal(new.axis, old.axis)
        assert new.smoothing_velocity == old.smoothing_velocity
    # the prior's Izz-only links violate the triangle inequality: the identified ones do not
    assert is_physical(result.prior_parameters, prior) is not None
    assert result.notes and 'no physical body' in result.notes[0]


def test_the_compressed_system_is_the_stacked_least_squares_problem():
    model = load_model(CONFIG / 'seed_robot_rigid.yaml')
    rng = np.random.default_rng(5)
    q, qd, qdd, tau = rng.uniform(-1, 1, (4, 5000, 6))  # more than one block of samples
    data = regression_data(model, q, qd, qdd, tau)
    stacked = torque_regressor_batch(model, q, qd, qdd)
    for _ in range(3):
        pi = rng.normal(size=parameter_count(model))
        expected = np.square(np.einsum('knp,p->kn', stacked, pi) - tau).sum(axis=0)
        np.testing.assert_allclose(data.squared_errors(pi), expected, rtol=1e-9)
    assert data.samples == 5000


def planar_with_link(length):
    tree = model_to_parameters(load_model(CONFIG / 'planar_2r.yaml'))
    tree['elbow']['origin_xyz'] = [length, 0.0, 0.0]
    return model_from_parameters(tree, 'planar 2R')


@pytest.mark.parametrize('length', [1.0, 0.8])
def test_planar_2r_base_parameters_are_those_of_the_closed_form(length):
    # Khalil and Dombre 2002, sec. 12.5: with l1 the first link's length, ZZ1R = ZZ1 + Ia1 +
    # l1^2 m2 and MX1R = MX1 + l1 m2; MY1, ZZ2, MX2, MY2, Ia2 and the four friction
    # parameters act alone; nothing else acts on the efforts of a planar arm.
    model = planar_with_link(length)
    rng = np.random.default_rng(11)
    q, qd, qdd = rng.uniform(-2, 2, (3, 400, 2))
    tau = inverse_dynamics_batch(model, q, qd, qdd)
    base = base_parameters(regression_data(model, q, qd, qdd, tau), model,
                           free_mask(model, GROUPS))
    found = {next(iter(terms)): terms for terms in base.combinations()}
    expected = {
        'shoulder.mcx': {'shoulder.mcx': 1.0, 'elbow.m': length},
        'shoulder.izz': {'shoulder.izz': 1.0, 'elbow.m': length ** 2,
                         'shoulder.armature': 1.0},
    }
    alone = ('shoulder.mcy', 'elbow.mcx', 'elbow.mcy', 'elbow.izz', 'shoulder.viscous',
             'shoulder.coulomb', 'elbow.armature', 'elbow.viscous', 'elbow.coulomb')
    expected.update({name: {name: 1.0} for name in alone})
    assert base.rank == 11
    assert set(found) == set(expected)
    for name, terms in expected.items():
        assert set(found[name]) == set(terms), name
        for key, value in terms.items():
            assert found[name][key] == pytest.approx(value, rel=1e-9), (name, key)
    acting = {key for terms in expected.values() for key in terms}
    assert {base.names[index] for index in base.no_effect} == set(base.names) - acting
    assert base.condition_number >= 1.0 and math.isfinite(base.condition_number)
    text = {format_combination(terms) for terms in base.combinations()}
    coefficient = '' if length == 1.0 else f'{length:g} '
    squared = '' if length == 1.0 else f'{length ** 2:g} '
    assert f'shoulder.mcx + {coefficient}elbow.m' in text
    assert f'shoulder.izz + {squared}elbow.m + shoulder.armature' in text


def test_where_unconstrained_least_squares_is_not_physical_the_fit_is():
    # Frictionless elbow, a short and noisy recording: least squares gives the elbow a
    # negative friction coefficient (a base parameter by itself, so no physical robot has
    # its values), and an inertia that no body has; the fit stays physical.
    prior = load_model(CONFIG / 'planar_2r.yaml')
    tree = model_to_parameters(prior)
    tree['shoulder']['friction'] = {'viscous': 0.2, 'coulomb': 0.3}
    true = model_from_parameters(tree, 'true robot')
    rng = np.random.default_rng(3)
    excitation = excitation_trajectory(prior, 4.0, 50.0, default_limits(prior), evaluations=0)
    q, qd, qdd, tau = recording(true, excitation, rng, sigma=1.0)
    result = identify(prior, regression_data(prior, q, qd, qdd, tau))
    names = result.base.names
    least_squares = dict(zip(names, result.least_squares))
    assert min(least_squares['elbow.viscous'], least_squares['elbow.coulomb']) < 0.0
    assert result.least_squares_problem is not None
    with pytest.raises(ConfigError):
        model_from_parameter_vector(prior, result.least_squares)
    assert is_physical(result.parameters, prior) is None
    fitted = dict(zip(names, result.parameters))
    assert min(fitted['elbow.viscous'], fitted['elbow.coulomb']) >= 0.0
    for joint in result.model.joints:
        assert joint.mass > 0.0 and np.linalg.eigvalsh(joint.inertia).min() >= 0.0


def test_pseudo_inertia_is_positive_semi_definite_exactly_for_bodies():
    rng = np.random.default_rng(13)
    for _ in range(50):
        half = rng.uniform(0.05, 0.5, 3)  # a box's half sizes [m], not too flat
        mass = rng.uniform(0.1, 5.0)
        moments = mass / 3 * (half @ half - half ** 2)  # principal moments of the box
        link, moved = physical_link(mass, rng.uniform(-0.3, 0.3, 3), np.diag(moments), 1e-3,
                                    0.2)
        assert not moved
        assert np.linalg.eigvalsh(pseudo_inertia(link)).min() > 0.0
        # a tensor violating the triangle inequality (an Izz-only link) is no body
        rod = physical_link(mass, np.zeros(3), np.diag([0.0, 0.0, moments[2]]), 1e-3, 0.2)
        assert rod[1]
        flat = np.zeros(10)
        flat[0], flat[9] = mass, moments[2]
        assert np.linalg.eigvalsh(pseudo_inertia(flat)).min() < 0.0


def test_the_excitation_is_at_rest_at_its_ends_within_its_limits_and_analytic():
    model = load_model(CONFIG / 'seed_robot_rigid.yaml')
    limits = default_limits(model, {'joint1': (-0.5, 1.5, 1.0)}, 'test')
    excitation = excitation_trajectory(model, 25.0, 200.0, limits, evaluations=30)
    assert excitation.period == pytest.approx(25.0 / 3)
    assert len(excitation.time) == 5001 and excitation.time[-1] == pytest.approx(25.0)
    for index in (0, -1):
        np.testing.assert_allclose(excitation.velocity[index], 0.0, atol=1e-12)
        np.testing.assert_allclose(excitation.acceleration[index], 0.0, atol=1e-12)
    margin = LIMIT_MARGIN * (limits.upper - limits.lower)
    span = excitation.position.max(axis=0) - excitation.position.min(axis=0)
    assert np.all(excitation.position >= limits.lower - 1e-12)
    assert np.all(excitation.position <= limits.upper + 1e-12)
    # scaled on a grid of 4001 points per period: the extremes between them are not further
    assert np.all(span <= margin * (1 + 1e-5))
    assert np.all(np.abs(excitation.velocity).max(axis=0)
                  <= LIMIT_MARGIN * limits.velocity * (1 + 1e-5))
    # each joint reaches one of its two bounds (the scale is as large as the limits allow)
    reached = np.isclose(span, margin, rtol=1e-3) | np.isclose(
        np.abs(excitation.velocity).max(axis=0), LIMIT_MARGIN * limits.velocity, rtol=1e-2)
    assert reached.all()
    # the derivatives are those of the position
    step = 1e-6
    time = excitation.time[100:110]
    arguments = (excitation.sine, excitation.cosine, excitation.offset, excitation.period)
    ahead, behind = (fourier_trajectory(time + shift, *arguments) for shift in (step, -step))
    _, velocity, acceleration = fourier_trajectory(time, *arguments)
    np.testing.assert_allclose((ahead[0] - behind[0]) / (2 * step), velocity, atol=1e-6)
    np.testing.assert_allclose((ahead[1] - behind[1]) / (2 * step), acceleration, atol=1e-6)
    assert excitation.condition_number <= excitation.initial_condition_number
    assert excitation.rank == 32


@pytest.mark.parametrize('text, message', [
    ('inertia,mass', "--identify: unknown group 'mass' (the groups are inertia, friction, "
                     "armature), got 'inertia,mass'"),
    ('friction,friction', "--identify: a group is named twice, got 'friction,friction'"),
    ('', "--identify: unknown group ''"),
])
def test_bad_groups_are_named(text, message):
    with pytest.raises(ConfigError, match='^' + message.replace('(', r'\(').replace(')', r'\)')):
        parse_groups(text)


def test_groups_select_their_parameters():
    model = load_model(CONFIG / 'planar_2r.yaml')
    assert parse_groups('armature,inertia') == ('inertia', 'armature')
    mask = free_mask(model, ('friction',))
    np.testing.assert_array_equal(np.flatnonzero(mask), [21, 22, 24, 25])
    assert free_mask(model, ('inertia',)).sum() == 20
    assert free_mask(model, ('armature',)).tolist().count(True) == 2


def test_a_motion_that_excites_nothing_is_an_error():
    model = load_model(CONFIG / 'planar_2r.yaml')
    still = np.zeros((50, 2))
    data = regression_data(model, still + 0.3, still, still, still)
    with pytest.raises(ConfigError, match='the motion excites none of the parameters'):
        identify(model, data, ('friction', 'armature'))


def test_identifying_only_friction_keeps_the_links():
    prior = load_model(CONFIG / 'planar_2r.yaml')
    tree = model_to_parameters(prior)
    for name in prior.joint_names:
        tree[name]['friction'] = {'viscous': 0.4, 'coulomb': 0.2}
    true = model_from_parameters(tree, 'true robot')
    rng = np.random.default_rng(17)
    excitation = excitation_trajectory(prior, 20.0, 50.0, default_limits(prior), evaluations=0)
    samples = recording(true, excitation, rng, sigma=0.01)
    result = identify(prior, regression_data(prior, *samples), ('friction',))
    pi = model_to_parameter_vector(result.model)
    np.testing.assert_array_equal(pi[:20], model_to_parameter_vector(prior)[:20])
    for joint in result.model.joints:
        assert joint.viscous_friction == pytest.approx(0.4, abs=0.01)
        assert joint.coulomb_friction == pytest.approx(0.2, abs=0.01)
        assert joint.armature == 0.0
