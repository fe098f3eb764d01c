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

"""Core numerics against independent references: seed document, closed forms, Pinocchio."""

import array
import math

from chains import (
    assert_close, assert_matrices_match, chain_model, joint, pinocchio_model, random_chain)
from inverse_dynamics import (
    coriolis_matrix, gravity_vector, inverse_dynamics, inverse_dynamics_batch, load_model,
    load_parameters_file, mass_and_coriolis, mass_matrix, model_from_node_parameters,
    model_from_parameters)
from inverse_dynamics.mathematics.dynamics import prepare
from inverse_dynamics.mathematics.kernels import gather_finite
import numpy as np
import pinocchio as pin
import pytest
import seed_case

# The seed document's case (test/seed_case.yaml).
SEED_Q, SEED_QD, SEED_QDD = seed_case.Q, seed_case.QD, seed_case.QDD


@pytest.fixture(scope='module')
def seed():
    return load_model(seed_case.SEED_FILE)


@pytest.fixture(scope='module')
def rigid():
    return load_model(seed_case.RIGID_FILE)


def test_seed_matches_the_printed_numbers(seed):
    mass, coriolis = mass_and_coriolis(seed, SEED_Q, SEED_QD)
    np.testing.assert_allclose(mass, seed_case.PRINTED_M, atol=5e-5, rtol=0)
    np.testing.assert_allclose(coriolis, seed_case.PRINTED_C, atol=5e-5, rtol=0)
    np.testing.assert_allclose(gravity_vector(seed, SEED_Q), seed_case.PRINTED_G, atol=5e-5,
                               rtol=0)
    np.testing.assert_allclose(inverse_dynamics(seed, SEED_Q, SEED_QD, SEED_QDD),
                               seed_case.PRINTED_TAU, atol=5e-5, rtol=0)


def test_seed_matches_the_unrounded_values(seed):
    mass = mass_matrix(seed, SEED_Q)
    assert mass[0, 0] == pytest.approx(seed_case.M11, abs=1e-9)
    assert mass[0, 1] == pytest.approx(seed_case.M12, abs=1e-9)
    np.testing.assert_allclose(gravity_vector(seed, SEED_Q)[:2], seed_case.G12,
                               atol=1e-9, rtol=0)
    np.testing.assert_allclose(
        inverse_dynamics(seed, SEED_Q, SEED_QD, SEED_QDD),
        seed_case.TAU, atol=1e-9, rtol=0)


def test_seed_coriolis_matches_the_symbolic_christoffel_form(seed):
    a1, a2, b2 = 0.1, 0.4, 0.2
    k_prime = a2 * (1.5 + 1.0 + 0.9 + 0.8) + b2 * 2.0
    s2 = math.sin(SEED_Q[1])
    qd1, qd2 = SEED_QD[:2]
    expected = np.zeros((6, 6))
    expected[0, 0] = -a1 * qd2 * s2 * k_prime
    expected[0, 1] = -a1 * s2 * (qd1 + qd2) * k_prime
    expected[1, 0] = a1 * qd1 * s2 * k_prime
    np.testing.assert_allclose(coriolis_matrix(seed, SEED_Q, SEED_QD), expected,
                               atol=1e-12, rtol=0)


def test_seed_with_vertical_gravity_loads_the_prismaticjoint():
    parameters = load_parameters_file(seed_case.SEED_FILE)
    parameters['gravity'] = [0.0, 0.0, -9.81]
    model = model_from_parameters(parameters, 'vertical')
    np.testing.assert_allclose(gravity_vector(model, SEED_Q), seed_case.G_VERTICAL, atol=1e-12)


def test_rigid_seed_matches_pinocchio_reference(rigid):
    np.testing.assert_allclose(mass_matrix(rigid, SEED_Q), seed_case.RIGID_M, atol=5e-5, rtol=0)
    np.testing.assert_allclose(gravity_vector(rigid, SEED_Q), seed_case.RIGID_G, atol=1e-6,
                               rtol=0)
    np.testing.assert_allclose(inverse_dynamics(rigid, SEED_Q, SEED_QD, SEED_QDD),
                               seed_case.RIGID_TAU, atol=1e-6, rtol=0)
    qd = np.array([0.2, 0.3, 0.1, 0.1, 0.1, 0.1])
    np.testing.assert_allclose(inverse_dynamics(rigid, SEED_Q, qd, SEED_QDD)[:2],
                               seed_case.RIGID_TAU12_MOVING_WRIST, atol=1e-6, rtol=0)


def planar_2r_closed_form(q, qd, qdd):
    """Return M, C, g, tau of config/planar_2r.yaml from the textbook formulas."""
    l1, lc1, lc2, m1, m2, gravity = 1.0, 0.5, 0.4, 2.0, 1.5, 9.81
    inertia1, inertia2 = m1 * l1 ** 2 / 12, m2 * 0.8 ** 2 / 12
    c2 = math.cos(q[1])
    h = -m2 * l1 * lc2 * math.sin(q[1])
    m12 = m2 * (lc2 ** 2 + l1 * lc2 * c2) + inertia2
    mass = np.array([
        [m1 * lc1 ** 2 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2) + inertia1 + inertia2,
         m12],
        [m12, m2 * lc2 ** 2 + inertia2]])
    coriolis = np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])
    c12 = math.cos(q[0] + q[1])
    weight = np.array([(m1 * lc1 + m2 * l1) * gravity * math.cos(q[0])
                       + m2 * lc2 * gravity * c12, m2 * lc2 * gravity * c12])
    return mass, coriolis, weight, mass @ qdd + coriolis @ qd + weight


def test_planar_2r_matches_its_closed_form():
    model = load_model(seed_case.CONFIG / 'planar_2r.yaml')
    rng = np.random.default_rng(2)
    for _ in range(50):
        q, qd, qdd = rng.uniform(-3, 3, (3, 2))
        mass, coriolis, weight, tau = planar_2r_closed_form(q, qd, qdd)
        np.testing.assert_allclose(mass_matrix(model, q), mass, rtol=0, atol=1e-12)
        np.testing.assert_allclose(coriolis_matrix(model, q, qd), coriolis, rtol=0, atol=1e-12)
        np.testing.assert_allclose(gravity_vector(model, q), weight, rtol=0, atol=1e-12)
        np.testing.assert_allclose(inverse_dynamics(model, q, qd, qdd), tau, rtol=0, atol=1e-11)


def test_pendulum_matches_its_closed_form():
    # A rod swinging about the base y axis; CoM at distance 0.7 m along -z when q = 0.
    mass, length, inertia = 1.3, 0.7, 0.02
    model = chain_model([joint('revolute', (0, 1, 0), mass, (0, 0, -length),
                               (inertia, 0, 0, inertia, 0, inertia))])
    for q, qd, qdd in [(0.3, 1.0, -2.0), (-2.0, -0.5, 0.7), (math.pi / 2, 3.0, 0.0)]:
        expected = (mass * length ** 2 + inertia) * qdd + mass * 9.81 * length * math.sin(q)
        assert inverse_dynamics(model, [q], [qd], [qdd])[0] == pytest.approx(expected, abs=1e-12)
        assert coriolis_matrix(model, [q], [qd])[0, 0] == pytest.approx(0.0, abs=1e-15)


def test_prismatic_chain_matches_its_closed_form():
    # Three slides along non-orthogonal unit axes a_i: M_ij = (sum of masses moved by both
    # joints) a_i . a_j; no Coriolis term; g_i = -(masses moved by joint i) a_i . gravity.
    axes = np.array([[1.0, 0, 0], [0.6, 0.8, 0], [0, 0.28, 0.96]])
    masses = np.array([3.0, 2.0, 0.5])
    gravity = np.array([0.3, -1.0, -9.81])
    model = chain_model([joint('prismatic', axis, mass, (0.1, -0.2, 0.3),
                               (0.1, 0.01, 0, 0.2, 0, 0.3), xyz=(0.2, 0.1, 0.0),
                               rpy=(0.0, 0.0, 0.0))
                         for axis, mass in zip(axes, masses)], gravity=gravity)
    moved = np.array([masses[index:].sum() for index in range(3)])
    mass = moved[np.maximum.outer(np.arange(3), np.arange(3))] * (axes @ axes.T)
    weight = -moved * (axes @ gravity)
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, qd, qdd = rng.uniform(-1, 1, (3, 3))
        np.testing.assert_allclose(mass_matrix(model, q), mass, atol=1e-12, rtol=0)
        np.testing.assert_allclose(coriolis_matrix(model, q, qd), 0.0, atol=1e-12)
        np.testing.assert_allclose(gravity_vector(model, q), weight, atol=1e-12, rtol=0)
        np.testing.assert_allclose(inverse_dynamics(model, q, qd, qdd), mass @ qdd + weight,
                                   atol=1e-12, rtol=0)


@pytest.mark.parametrize('seed_value', range(200))
def test_random_chain_matches_pinocchio(seed_value):
    rng = np.random.default_rng(1000 + seed_value)
    model = random_chain(rng, dof=2 + seed_value % 7)
    chain = pinocchio_model(model)
    data = chain.createData()
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
        assert_matrices_match(model, chain, data, q, qd)
        assert_close(inverse_dynamics(model, q, qd, qdd), pin.rnea(chain, data, q, qd, qdd))


@pytest.mark.parametrize('seed_value', range(20))
def test_identities_hold_on_random_chains(seed_value):
    rng = np.random.default_rng(5000 + seed_value)
    model = random_chain(rng, dof=2 + seed_value % 7)
    q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
    mass, coriolis = mass_and_coriolis(model, q, qd)
    # M symmetric positive definite
    np.testing.assert_array_equal(mass, mass.T)
    assert np.linalg.eigvalsh(mass).min() > 0
    # dM/dt - 2 C skew-symmetric, dM/dt by central differences along qd
    step = 1e-6
    mass_dot = (mass_matrix(model, q + step * qd) - mass_matrix(model, q - step * qd)) / (2 * step)
    skew = mass_dot - 2 * coriolis
    scale = max(1.0, float(np.abs(mass_dot).max()))
    np.testing.assert_allclose(skew, -skew.T, atol=1e-7 * scale, rtol=0)
    # the two tau paths: RNEA and M qdd + C qd + g
    tau = inverse_dynamics(model, q, qd, qdd)
    assert_close(tau, mass @ qdd + coriolis @ qd + gravity_vector(model, q), rtol=1e-12)
    # switching gravity off removes exactly g
    assert_close(inverse_dynamics(model, q, qd, qdd, include_gravity=False),
                 mass @ qdd + coriolis @ qd, rtol=1e-12)


def test_coriolis_is_symmetric_in_its_velocity_arguments():
    # Christoffel symbols are symmetric in the last two indices: C(q, u) w == C(q, w) u,
    # which singles out the Christoffel C among the matrices with dM/dt - 2C skew.
    rng = np.random.default_rng(7)
    model = random_chain(rng, dof=6)
    q, u, w = rng.uniform(-2, 2, (3, 6))
    assert_close(coriolis_matrix(model, q, u) @ w, coriolis_matrix(model, q, w) @ u,
                 rtol=1e-12)


def test_batch_equals_single_calls():
    rng = np.random.default_rng(11)
    model = random_chain(rng, dof=7)
    q, qd, qdd = rng.uniform(-2, 2, (3, 50, 7))
    batch = inverse_dynamics_batch(model, q, qd, qdd)
    single = np.array([inverse_dynamics(model, *sample) for sample in zip(q, qd, qdd)])
    np.testing.assert_array_equal(batch, single)
    no_gravity = inverse_dynamics_batch(model, q, qd, qdd, include_gravity=False)
    assert_close(no_gravity[3], inverse_dynamics(model, q[3], qd[3], qdd[3],
                                                 include_gravity=False), rtol=1e-15)


def test_long_chain_matches_pinocchio():
    rng = np.random.default_rng(13)
    model = random_chain(rng, dof=25)
    chain = pinocchio_model(model)
    data = chain.createData()
    q, qd, qdd = rng.uniform(-2, 2, (3, 25))
    assert_close(inverse_dynamics(model, q, qd, qdd), pin.rnea(chain, data, q, qd, qdd))
    assert_close(coriolis_matrix(model, q, qd), pin.computeCoriolisMatrix(chain, data, q, qd))
    expected_mass = pin.crba(chain, data, q).copy()
    assert_close(mass_matrix(model, q), np.triu(expected_mass) + np.triu(expected_mass, 1).T)
    assert_close(gravity_vector(model, q), pin.computeGeneralizedGravity(chain, data, q))


@pytest.mark.parametrize('call', [
    lambda model: inverse_dynamics(model, [0.0] * 5, [0.0] * 6, [0.0] * 6),
    lambda model: mass_matrix(model, np.zeros((6, 1))),
    lambda model: coriolis_matrix(model, [0.0] * 6, [0.0] * 7),
    lambda model: gravity_vector(model, []),
    lambda model: inverse_dynamics_batch(model, np.zeros((4, 6)), np.zeros((4, 6)),
                                         np.zeros((3, 6))),
    lambda model: inverse_dynamics_batch(model, np.zeros(6), np.zeros(6), np.zeros(6)),
])
def test_wrong_shapes_raise_instead_of_reading_out_of_bounds(seed, call):
    with pytest.raises(ValueError, match='expected|differ'):
        call(seed)


def test_gather_finite_reads_array_buffers_by_index():
    source = array.array('d', [0.5, -1.0, 2.5, 7.0])
    out = np.empty(3)
    assert gather_finite(source, np.array([2, 0, 3], dtype=np.intp), out)
    np.testing.assert_array_equal(out, [2.5, 0.5, 7.0])
    source[0] = float('nan')
    assert not gather_finite(source, np.array([2, 0, 3], dtype=np.intp), out)
    source[0] = float('inf')
    assert not gather_finite(source, np.array([0, 1, 2], dtype=np.intp), out)
    assert gather_finite(source, np.array([1, 2, 3], dtype=np.intp), out)


def test_saturated_inverse_dynamics_is_the_rnea_clipped_to_the_limits(seed):
    tau = inverse_dynamics(seed, SEED_Q, SEED_QD, SEED_QDD)
    limits = np.array([5.0, np.inf, 0.1, np.inf, 0.005, 1.0])
    parameters = load_parameters_file(seed_case.SEED_FILE)
    parameters.update({f'{name}.effort_limit': limit
                       for name, limit in zip(seed.joint_names, limits) if limit < np.inf})
    limited = prepare(model_from_node_parameters(parameters))
    out = np.empty(6)
    flags = np.zeros(6, dtype=bool)
    clipped = limited.saturated_inverse_dynamics(SEED_Q, SEED_QD, SEED_QDD, SEED_QD, out, flags)
    assert clipped == 3
    np.testing.assert_array_equal(flags, [True, False, True, False, True, False])
    np.testing.assert_array_equal(out, np.clip(tau, -limits, limits))
    # without limits: exactly the RNEA, flags cleared; zero gravity removes g(q)
    clipped = prepare(seed).saturated_inverse_dynamics(SEED_Q, SEED_QD, SEED_QDD, SEED_QD, out,
                                                       flags,
                                                       include_gravity=False)
    assert clipped == 0 and not flags.any()
    np.testing.assert_array_equal(
        out, inverse_dynamics(seed, SEED_Q, SEED_QD, SEED_QDD, include_gravity=False))
    # negative side, and a non-finite input reported as -1
    ones = prepare(model_from_node_parameters(dict(parameters, **{
        f'{name}.effort_limit': 1.0 for name in seed.joint_names})))
    assert ones.saturated_inverse_dynamics(SEED_Q, SEED_QD, -100 * SEED_QDD, SEED_QD, out,
                                           flags) > 0
    assert out.min() == -1.0
    qd = SEED_QD.copy()
    qd[0] = np.nan
    assert limited.saturated_inverse_dynamics(SEED_Q, qd, SEED_QDD, qd, out, flags) == -1


def test_prepared_rows_are_read_only_and_shared_perchain_model(seed):
    prepared = prepare(seed)
    assert prepare(seed) is prepared
    with pytest.raises(ValueError):
        prepared._packed[0, 0] = 1.0
    again = load_model(seed_case.SEED_FILE)
    assert prepare(again) is not prepared
