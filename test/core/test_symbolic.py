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

"""Closed-form M, C, g and Jacobians against the numeric dynamics, the seed document and 2R."""

import json
import math
import subprocess
import sys

from inverse_dynamics import (
    ConfigError, coriolis_matrix, gravity_vector, load_model, mass_matrix, model_from_parameters)
from inverse_dynamics.mathematics import symbolic
from inverse_dynamics.mathematics.kinematics import com_jacobians, forward_kinematics
from inverse_dynamics.mathematics.model import rpy_to_matrix
import numpy as np
import pytest
import seed_case
from support import CONFIG
import sympy as sp

SEED_Q, SEED_QD = seed_case.Q, seed_case.QD


def random_four_joint_chain():
    """Return a fixed random 4-joint chain: R, P, R, R, tilted axes, rpy, dense inertias, drive."""
    rng = np.random.default_rng(42)
    parameters = {'joints': ['a', 'b', 'c', 'd'], 'gravity': [1.5, -2.0, -9.0]}
    for name, kind in zip(parameters['joints'], ('revolute', 'prismatic', 'revolute',
                                                 'revolute')):
        moments = rng.uniform(0.01, 0.5, 3)
        rotation = rpy_to_matrix(rng.uniform(-math.pi, math.pi, 3))
        inertia = rotation @ np.diag(moments[[1, 0, 0]] + moments[[2, 2, 1]]) @ rotation.T
        parameters.update({
            f'{name}.type': kind,
            f'{name}.axis': rng.normal(size=3).tolist(),
            f'{name}.mass': float(rng.uniform(0.5, 3.0)),
            f'{name}.com': rng.uniform(-0.3, 0.3, 3).tolist(),
            f'{name}.origin_xyz': rng.uniform(-0.5, 0.5, 3).tolist(),
            f'{name}.origin_rpy': rng.uniform(-math.pi, math.pi, 3).tolist(),
        })
        parameters.update({f'{name}.inertia.{key}': float(inertia[row, col])
                           for key, row, col in (('ixx', 0, 0), ('ixy', 0, 1), ('ixz', 0, 2),
                                                 ('iyy', 1, 1), ('iyz', 1, 2), ('izz', 2, 2))})
        parameters[f'{name}.armature'] = float(rng.uniform(0.01, 0.2))
    model = model_from_parameters(parameters, 'random four-joint chain')
    assert np.all(np.abs(np.array([joint.axis for joint in model.joints])) > 1e-3)
    return model


MODELS = {
    'seed': lambda: load_model(CONFIG / 'seed_robot.yaml'),
    'rigid': lambda: load_model(CONFIG / 'seed_robot_rigid.yaml'),
    'planar': lambda: load_model(CONFIG / 'planar_2r.yaml'),
    'random': random_four_joint_chain,
}
CASES = [(name, symbolic_parameters) for name in MODELS for symbolic_parameters in (False, True)]


@pytest.fixture(scope='module')
def derived():
    """Derive every case once: (model, SymbolicDynamics, SymbolicJacobians) by case."""
    results = {}
    for name, symbolic_parameters in CASES:
        model = MODELS[name]()
        results[name, symbolic_parameters] = (
            model, symbolic.symbolic_dynamics(model, symbolic_parameters),
            symbolic.symbolic_jacobians(model, symbolic_parameters))
    return results


def numeric(result, expressions):
    """Return a function of (q, qd) evaluating the expressions with the parameter values."""
    values = {sp.Symbol(name, real=True): sp.Rational(repr(value))
              for name, (_, value) in result.parameters.items()}
    substituted = [sp.ImmutableMatrix(expr).xreplace(values) for expr in expressions]
    assert all(symbol in result.q + result.qd
               for expr in substituted for symbol in expr.free_symbols)
    function = sp.lambdify([result.q, result.qd], substituted, modules='numpy')
    return lambda q, qd: [np.array(value, dtype=float) for value in function(q, qd)]


def assert_close(actual, expected, tolerance=1e-12):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tolerance * scale)


@pytest.mark.parametrize('name, symbolic_parameters', CASES)
def test_expressions_equal_the_numeric_dynamics(derived, name, symbolic_parameters):
    model, result, _ = derived[name, symbolic_parameters]
    assert bool(result.parameters) == symbolic_parameters
    evaluate = numeric(result, [result.mass_matrix, result.coriolis_matrix,
                                result.gravity_vector])
    rng = np.random.default_rng(7)
    for _ in range(6):
        q, qd = rng.uniform(-2.5, 2.5, (2, model.dof))
        mass, coriolis, weight = evaluate(q, qd)
        assert_close(mass, mass_matrix(model, q))
        assert_close(coriolis, coriolis_matrix(model, q, qd))
        assert_close(weight.ravel(), gravity_vector(model, q))


@pytest.mark.parametrize('name, symbolic_parameters', CASES)
def test_jacobians_equal_the_numeric_kinematics(derived, name, symbolic_parameters):
    model, _, result = derived[name, symbolic_parameters]
    evaluate = numeric(result, list(result.centres_of_mass + result.linear + result.angular))
    rng = np.random.default_rng(8)
    dof = model.dof
    for _ in range(5):
        q = rng.uniform(-2.5, 2.5, dof)
        values = evaluate(q, np.zeros(dof))
        linear, angular = com_jacobians(model, q)
        assert_close(np.array(values[:dof])[:, :, 0], forward_kinematics(model, q).centres_of_mass)
        assert_close(np.array(values[dof:2 * dof]), linear)
        assert_close(np.array(values[2 * dof:]), angular)


def seed_symbols(result):
    """Return the document's a1, a2, b2 and m2..m6 as the result's symbols, checking the keys."""
    keys = {'a1': 'joint2.origin_xyz[0]', 'a2': 'joint3.origin_xyz[0]', 'b2': 'joint2.com[0]'}
    keys.update({f'm{index}': f'joint{index}.mass' for index in range(2, 7)})
    by_key = {key: name for name, (key, _) in result.parameters.items()}
    return {symbol: result.symbols[by_key[key]] for symbol, key in keys.items()}


def test_seed_coriolis_is_the_documents(derived):
    _, result, _ = derived['seed', True]
    s = seed_symbols(result)
    qd1, qd2 = result.qd[:2]
    sin2 = sp.sin(result.q[1])
    k_prime = s['a2'] * (s['m3'] + s['m4'] + s['m5'] + s['m6']) + s['b2'] * s['m2']
    expected = sp.zeros(6, 6)
    expected[0, 0] = -s['a1'] * qd2 * sin2 * k_prime
    expected[0, 1] = -s['a1'] * sin2 * (qd1 + qd2) * k_prime
    expected[1, 0] = s['a1'] * qd1 * sin2 * k_prime
    for i in range(6):
        for j in range(6):
            entry = result.coriolis_matrix[i, j]
            if expected[i, j] == 0:
                assert entry == 0, (i, j, entry)
            else:
                assert sp.simplify(entry - expected[i, j]) == 0, (i, j, entry)
    assert result.parameters[str(s['a1'])] == ('joint2.origin_xyz[0]', 0.1)
    assert result.parameters[str(s['a2'])] == ('joint3.origin_xyz[0]', 0.4)
    assert result.parameters[str(s['b2'])] == ('joint2.com[0]', 0.2)


def test_seed_matches_the_printed_numbers(derived):
    # the document's printout at its state, 4 decimals
    _, result, _ = derived['seed', False]
    mass, coriolis, weight = numeric(result, [result.mass_matrix, result.coriolis_matrix,
                                              result.gravity_vector])(SEED_Q, SEED_QD)
    np.testing.assert_allclose(mass, seed_case.PRINTED_M, rtol=0, atol=5e-5)
    np.testing.assert_allclose(coriolis, seed_case.PRINTED_C, rtol=0, atol=5e-5)
    np.testing.assert_allclose(weight.ravel(), seed_case.PRINTED_G, rtol=0, atol=5e-5)


def test_seed_jacobians_are_the_documents(derived):
    _, _, result = derived['seed', True]
    s = seed_symbols(result)
    q1, q2, q3 = result.q[:3]
    expected_j3v = sp.Matrix([
        [-s['a2'] * sp.sin(q1 + q2) - s['a1'] * sp.sin(q1), -s['a2'] * sp.sin(q1 + q2), 0, 0, 0,
         0],
        [s['a2'] * sp.cos(q1 + q2) + s['a1'] * sp.cos(q1), s['a2'] * sp.cos(q1 + q2), 0, 0, 0, 0],
        [0, 0, -1, 0, 0, 0]])
    assert sp.simplify(result.linear[2] - expected_j3v) == sp.zeros(3, 6)
    assert result.linear[0] == sp.zeros(3, 6)
    columns = [[1, 0, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0],
               [1, 1, 0, 1, 0, 0], [1, 1, 0, 1, 1, 0], [1, 1, 0, 1, 1, 1]]
    for angular, row in zip(result.angular, columns):
        assert angular == sp.Matrix([[0] * 6, [0] * 6, row])
    assert result.centres_of_mass[2][2] == result.symbols['oz2'] - q3


def planar_closed_form(m1, m2, l1, lc1, lc2, inertia1, inertia2, gravity, q, qd, cos, sin):
    """Return M, C, g of the header of config/planar_2r.yaml (Spong et al. 2006, 7.4.1)."""
    h = -m2 * l1 * lc2 * sin(q[1])
    m12 = m2 * (lc2 ** 2 + l1 * lc2 * cos(q[1])) + inertia2
    mass = [[m1 * lc1 ** 2 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * cos(q[1]))
             + inertia1 + inertia2, m12], [m12, m2 * lc2 ** 2 + inertia2]]
    coriolis = [[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0]]
    weight = [(m1 * lc1 + m2 * l1) * gravity * cos(q[0]) + m2 * lc2 * gravity * cos(q[0] + q[1]),
              m2 * lc2 * gravity * cos(q[0] + q[1])]
    return mass, coriolis, weight


def test_planar_2r_is_the_closed_form_symbolically(derived):
    _, result, _ = derived['planar', True]
    names = {key: result.symbols[name] for name, (key, _) in result.parameters.items()}
    mass, coriolis, weight = planar_closed_form(
        names['shoulder.mass'], names['elbow.mass'], names['elbow.origin_xyz[0]'],
        names['shoulder.com[0]'], names['elbow.com[0]'], names['shoulder.inertia.izz'],
        names['elbow.inertia.izz'], sp.Rational('9.81'), result.q, result.qd, sp.cos, sp.sin)
    assert sp.simplify(result.mass_matrix - sp.Matrix(mass)) == sp.zeros(2, 2)
    assert sp.simplify(result.coriolis_matrix - sp.Matrix(coriolis)) == sp.zeros(2, 2)
    assert sp.simplify(result.gravity_vector - sp.Matrix(weight)) == sp.zeros(2, 1)


def test_planar_2r_is_the_closed_form_numerically(derived):
    _, result, _ = derived['planar', False]
    evaluate = numeric(result, [result.mass_matrix, result.coriolis_matrix,
                                result.gravity_vector])
    rng = np.random.default_rng(9)
    for _ in range(6):
        q, qd = rng.uniform(-3, 3, (2, 2))
        expected = planar_closed_form(2.0, 1.5, 1.0, 0.5, 0.4, 2.0 / 12, 1.5 * 0.8 ** 2 / 12,
                                      9.81, q, qd, math.cos, math.sin)
        for actual, value in zip(evaluate(q, qd), expected):
            assert_close(actual.reshape(np.shape(value)), np.array(value))


@pytest.mark.parametrize('name', ['seed', 'planar'])
def test_mass_derivative_minus_twice_coriolis_is_skew(derived, name):
    # dM/dt - 2 C is skew-symmetric for the Christoffel C (Spong et al. 2006, property 7.5.2)
    _, result, _ = derived[name, True]
    mass_dot = sum((result.mass_matrix.diff(angle) * rate
                    for angle, rate in zip(result.q, result.qd)), sp.zeros(len(result.q)))
    skew = mass_dot - 2 * result.coriolis_matrix
    assert sp.simplify(skew + skew.T) == sp.zeros(len(result.q))


# The random chain with symbolic parameters is left out for time (its strings take 10 s to parse
# and expand); with numeric parameters it covers the long exact rationals.
@pytest.mark.parametrize('name, symbolic_parameters',
                         [case for case in CASES if case != ('random', True)])
def test_json_strings_parse_back_to_the_same_expressions(derived, name, symbolic_parameters):
    model, result, jacobians = derived[name, symbolic_parameters]
    table = json.loads(json.dumps(symbolic.dynamics_dict(result)))
    assert table['joint_names'] == list(model.joint_names)
    assert table['symbols']['q'] == [f'q{index}' for index in range(1, model.dof + 1)]
    assert table['symbols']['qd'] == [f'qd{index}' for index in range(1, model.dof + 1)]
    assert table['symbols']['parameters'] == {
        name: {'key': key, 'value': value} for name, (key, value) in result.parameters.items()}
    symbols = result.symbols

    def parse(rows):
        # parse each string first: sympy.Matrix would sympify strings without the real symbols
        if isinstance(rows[0], str):
            return sp.Matrix([sp.sympify(text, locals=symbols) for text in rows])
        return sp.Matrix([[sp.sympify(text, locals=symbols) for text in row] for row in rows])

    def assert_same(parsed, matrix):
        # sympify evaluates 981*(a + b) as 981*a + 981*b, so compare the expanded difference
        assert parsed.shape == matrix.shape
        assert (parsed - matrix).expand() == sp.zeros(*matrix.shape)

    assert_same(parse(table['M']), result.mass_matrix)
    assert_same(parse(table['C']), result.coriolis_matrix)
    assert_same(parse(table['g']), result.gravity_vector)
    links = json.loads(json.dumps(symbolic.jacobians_dict(jacobians)))['links']
    for link, centre, linear, angular in zip(links, jacobians.centres_of_mass, jacobians.linear,
                                             jacobians.angular):
        assert_same(parse(link['com']), centre)
        assert_same(parse(link['Jv']), linear)
        assert_same(parse(link['Jw']), angular)


def test_mass_matrix_depends_only_on_the_joints_it_should(derived):
    # M never depends on q1, and M_NN is a constant (Spong et al. 2006, sec. 7.4)
    for symbolic_parameters in (False, True):
        _, result, _ = derived['random', symbolic_parameters]
        assert result.q[0] not in result.mass_matrix.free_symbols
        assert not result.mass_matrix[3, 3].free_symbols & set(result.q)


def test_rounding_noise_leaves_no_terms():
    # A last link with its CoM on its joint axis and an isotropic inertia looks the same at any
    # q4, so M does not depend on q4. The chain's tilted axes and rpy angles make rotations that
    # are orthonormal to 1e-16 only; without dropping that noise, 1e-17 cos(q4) terms remain.
    parameters = parameters_of(random_four_joint_chain())
    parameters['d.com'] = [0.0, 0.0, 0.0]
    parameters.update({f'd.inertia.{key}': value for key, value in (
        ('ixx', 0.2), ('ixy', 0.0), ('ixz', 0.0), ('iyy', 0.2), ('iyz', 0.0), ('izz', 0.2))})
    model = model_from_parameters(parameters, 'symmetric last link')
    result = symbolic.symbolic_dynamics(model)
    assert result.q[3] not in result.mass_matrix.free_symbols
    evaluate = numeric(result, [result.mass_matrix])
    for q in ([0.3, -0.2, 1.2, 0.4], [-1.0, 0.5, 2.0, -2.5]):
        assert_close(evaluate(q, [0.0] * 4)[0], mass_matrix(model, q))


def test_urdf_rounded_right_angles_are_exact():
    # URDF files write pi/2 as 1.57079632679: the rotation entries are taken as 0 and 1.
    parameters = parameters_of(load_model(CONFIG / 'planar_2r.yaml'))
    parameters['elbow.origin_rpy'] = [math.pi / 2, 0.0, 0.0]
    exact = symbolic.symbolic_dynamics(model_from_parameters(parameters, 'pi/2'))
    parameters['elbow.origin_rpy'] = [1.57079632679, 0.0, 0.0]
    rounded = symbolic.symbolic_dynamics(model_from_parameters(parameters, '1.57079632679'))
    assert rounded.mass_matrix == exact.mass_matrix
    assert rounded.coriolis_matrix == exact.coriolis_matrix
    assert rounded.gravity_vector == exact.gravity_vector
    model = model_from_parameters(parameters, '1.57079632679')
    evaluate = numeric(rounded, [rounded.mass_matrix])
    for q in ([0.3, -1.2], [2.0, 0.7]):
        assert_close(evaluate(q, [0.0, 0.0])[0], mass_matrix(model, q), tolerance=1e-9)


def test_parameter_symbols_follow_the_naming_scheme(derived):
    _, result, _ = derived['rigid', True]
    assert result.parameters['m5'] == ('joint5.mass', 0.9)
    assert result.parameters['cx5'] == ('joint5.com[0]', 0.1)
    assert result.parameters['cy5'] == ('joint5.com[1]', 0.1)
    assert result.parameters['cz5'] == ('joint5.com[2]', -0.1)
    assert result.parameters['oz2'] == ('joint2.origin_xyz[2]', 0.6)
    assert result.parameters['Izz3'] == ('joint3.inertia.izz', 0.001)
    # zeros stay numbers: no symbol for joint3's com or joint1's origin
    assert not {'cx3', 'cy3', 'cz3', 'ox1', 'oy1', 'oz1', 'Ixx1'} & set(result.parameters)
    _, result, _ = derived['random', True]
    # dense inertia: all six entries of every link; joints named by index, not by name
    assert {f'I{entry}{index}' for entry in ('xx', 'xy', 'xz', 'yy', 'yz', 'zz')
            for index in range(1, 5)} <= set(result.parameters)
    assert result.parameters['Ixy2'][0] == 'b.inertia.ixy'
    # the drives' armature: on M's diagonal only
    assert result.parameters['Ia2'][0] == 'b.armature'
    armature = {sp.Symbol(f'Ia{index}', real=True) for index in range(1, 5)}
    for i in range(4):
        for j in range(4):
            entry = sp.expand(result.mass_matrix[i, j])
            assert (armature & entry.free_symbols) == (
                {sp.Symbol(f'Ia{i + 1}', real=True)} if i == j else set())
            if i == j:
                assert entry.coeff(sp.Symbol(f'Ia{i + 1}', real=True)) == 1


def _entry_lines(text, names):
    lines = [line for line in text.split('\n') if line.split(' = ')[0] in names]
    return {line.split(' = ', 1)[0]: line.split(' = ', 1)[1] for line in lines}


def test_text_lists_every_non_zero_entry_once(derived):
    model, result, _ = derived['rigid', True]
    text = symbolic.dynamics_text(result)
    symbols = result.symbols
    expected = {}
    for name, matrix in (('M', result.mass_matrix), ('C', result.coriolis_matrix)):
        for i in range(6):
            for j in range(i if name == 'M' else 0, 6):
                if matrix[i, j] != 0:
                    expected[f'{name}{i + 1}{j + 1}'] = matrix[i, j]
    expected.update({f'g{i + 1}': entry for i, entry in enumerate(result.gravity_vector)
                     if entry != 0})
    labels = [f'{name}{i}{j}' for name in 'MC' for i in range(1, 7) for j in range(1, 7)]
    lines = _entry_lines(text, labels + [f'g{i}' for i in range(1, 7)])
    assert set(lines) == set(expected)
    assert text.count('\nC21 = ') == 1
    values = dict(zip(result.q + result.qd, [0.3, -0.7, 0.1, 1.1, -2.0, 0.5] * 2))
    values.update({symbols[name]: value for name, (_, value) in result.parameters.items()})
    for label, entry in expected.items():
        shown = sp.sympify(lines[label], locals=symbols)
        assert float(shown.xreplace(values)) == pytest.approx(float(entry.xreplace(values)),
                                                              abs=1e-12)
    assert '  cy5 = 0.1 [m]: joint5.com[1]' in text.split('\n')


def test_text_shows_short_rationals_as_decimals(derived):
    _, result, _ = derived['seed', True]
    text = symbolic.dynamics_text(result)
    lines = _entry_lines(text, ['g1', 'g2'])
    assert '9.81*' in lines['g2'] and '981' not in lines['g2']
    _, result, _ = derived['seed', False]
    lines = _entry_lines(symbolic.dynamics_text(result), ['C12'])
    a1_k_prime = 0.1 * (0.4 * (1.5 + 1.0 + 0.9 + 0.8) + 0.2 * 2.0)  # the document's a1 K'
    assert lines['C12'] == f'-{a1_k_prime:.3f}*(qd1 + qd2)*sin(q2)'


def test_latex_has_one_row_per_non_zero_entry(derived):
    _, result, _ = derived['seed', True]
    latex = symbolic.dynamics_latex(result)
    body = latex.split('\\begin{align*}\n')[1].split('\n\\end{align*}')[0].split(' \\\\\n')
    labels = [row.split(' &= ')[0] for row in body]
    non_zero = sum(1 for i in range(6) for j in range(i, 6) if result.mass_matrix[i, j] != 0)
    assert len(labels) == non_zero + 3 + 2
    assert labels[-5:] == ['C_{11}', 'C_{12}', 'C_{21}', 'g_{1}', 'g_{2}']
    assert '\\dot{q}_{1}' in body[-4] and 'o_{x,2}' in body[-4] and 'm_{6}' in body[-4]
    assert all(line.startswith('%') for line in latex.split('\\begin{align*}')[0].split('\n')
               if line)


def test_jacobian_text_rows_parse_back(derived):
    _, _, result = derived['seed', True]
    lines = symbolic.jacobians_text(result).split('\n')
    symbols = result.symbols
    for index in range(1, 7):
        start = lines.index(f'J{index}v =')
        rows = [sp.sympify(line, locals=symbols) for line in lines[start + 1:start + 4]]
        assert sp.simplify(sp.Matrix(rows) - result.linear[index - 1]) == sp.zeros(3, 6)
        start = lines.index(f'J{index}w =')
        rows = [sp.sympify(line, locals=symbols) for line in lines[start + 1:start + 4]]
        assert sp.Matrix(rows) == result.angular[index - 1]
    p3 = next(line for line in lines if line.startswith('p3 = ')).split(' = ', 1)[1]
    assert sp.Matrix(sp.sympify(p3, locals=symbols)) == result.centres_of_mass[2]
    assert 'p_{3} &= ' in symbolic.jacobians_latex(result)


def test_progress_reports_each_matrix():
    lines = []
    symbolic.symbolic_dynamics(load_model(CONFIG / 'planar_2r.yaml'), progress=lines.append)
    stages = [next(index for index, line in enumerate(lines) if f'deriving {name} (' in line)
              for name in 'MCg']
    assert stages == sorted(stages)
    assert lines[-1].endswith('done')
    assert not any('may take long' in line for line in lines)


class _Stop(Exception):
    pass


def _first_line(model, function):
    """Return the first progress line of a derivation, stopping it there."""
    lines = []

    def progress(line):
        lines.append(line)
        raise _Stop

    with pytest.raises(_Stop):
        function(model, progress=progress)
    return lines[0]


def _planar_chain(dof):
    parameters = {'joints': [f'link{index}' for index in range(dof)]}
    for index in range(dof):
        parameters.update({f'link{index}.type': 'revolute', f'link{index}.axis': [0.0, 0.0, 1.0],
                           f'link{index}.mass': 1.0, f'link{index}.com': [0.5, 0.0, 0.0],
                           f'link{index}.origin_xyz': [1.0, 0.0, 0.0]})
    return model_from_parameters(parameters, f'{dof}-link chain')


@pytest.mark.parametrize('function', [symbolic.symbolic_dynamics, symbolic.symbolic_jacobians])
def test_a_large_model_warns_first_that_it_may_take_long(function):
    line = _first_line(_planar_chain(symbolic.LARGE_MODEL_DOF + 1), function)
    assert f'{symbolic.LARGE_MODEL_DOF + 1} joints' in line and 'may take long' in line
    line = _first_line(_planar_chain(symbolic.LARGE_MODEL_DOF), function)
    assert 'may take long' not in line


@pytest.mark.parametrize('function', [symbolic.symbolic_dynamics, symbolic.symbolic_jacobians])
@pytest.mark.parametrize('arguments, message', [
    (('config/seed_robot.yaml',), 'model: expected a RobotModel, got str'),
    ((None,), 'model: expected a RobotModel, got NoneType'),
    (('seed', 'yes'), 'symbolic_parameters: expected True or False'),
    (('seed', 1), 'symbolic_parameters: expected True or False'),
    (('seed', False, 'print'), 'progress: expected a function'),
])
def test_bad_arguments_raise_a_specific_error(function, arguments, message):
    if arguments[0] == 'seed':
        arguments = (load_model(CONFIG / 'seed_robot.yaml'),) + arguments[1:]
    with pytest.raises(TypeError, match=message):
        function(*arguments)


@pytest.mark.parametrize('formatter, wrong', [
    (symbolic.dynamics_text, 'jacobians'), (symbolic.dynamics_latex, 'jacobians'),
    (symbolic.dynamics_dict, 'jacobians'), (symbolic.jacobians_text, 'dynamics'),
    (symbolic.jacobians_latex, 'dynamics'), (symbolic.jacobians_dict, None),
])
def test_formatters_reject_the_other_result(derived, formatter, wrong):
    _, dynamics, jacobians = derived['planar', False]
    result = {'dynamics': dynamics, 'jacobians': jacobians, None: 'M = 0'}[wrong]
    with pytest.raises(TypeError, match=r'result: expected a Symbolic(Dynamics|Jacobians), got'):
        formatter(result)


def test_missing_sympy_says_what_to_install(monkeypatch):
    model = load_model(CONFIG / 'planar_2r.yaml')
    monkeypatch.setitem(sys.modules, 'sympy', None)
    with pytest.raises(ConfigError, match=r'needs sympy.*pip install sympy'):
        symbolic.require_sympy()
    with pytest.raises(ConfigError, match='pip install sympy'):
        symbolic.symbolic_dynamics(model)
    with pytest.raises(ConfigError, match='pip install sympy'):
        symbolic.symbolic_jacobians(model)


def test_importing_needs_no_sympy_and_the_core_never_loads_it():
    code = ('import sys; sys.modules["sympy"] = None; '
            'import inverse_dynamics, inverse_dynamics.mathematics.kinematics, '
            'inverse_dynamics.mathematics.symbolic; '
            'from inverse_dynamics import ConfigError; '
            'model = inverse_dynamics.load_model(sys.argv[1])\n'
            'try:\n'
            '    inverse_dynamics.mathematics.symbolic.symbolic_dynamics(model)\n'
            'except ConfigError as error:\n'
            '    print(error)\n')
    output = subprocess.run([sys.executable, '-c', code, str(CONFIG / 'planar_2r.yaml')],
                            capture_output=True, text=True, check=True).stdout
    assert 'pip install sympy' in output
    code = ('import sys, inverse_dynamics, inverse_dynamics.mathematics.kinematics; '
            'import inverse_dynamics.mathematics.symbolic; print("sympy" in sys.modules)')
    output = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            check=True).stdout
    assert output.strip() == 'False'


def parameters_of(model):
    """Return flat parameters that rebuild ``model``."""
    parameters = {'joints': list(model.joint_names), 'gravity': model.gravity.tolist()}
    for joint in model.joints:
        parameters.update({
            f'{joint.name}.type': joint.joint_type, f'{joint.name}.axis': joint.axis.tolist(),
            f'{joint.name}.origin_xyz': joint.origin_xyz.tolist(),
            f'{joint.name}.origin_rpy': joint.origin_rpy.tolist(),
            f'{joint.name}.mass': joint.mass, f'{joint.name}.com': joint.com.tolist()})
        parameters.update({f'{joint.name}.inertia.{key}': float(joint.inertia[row, col])
                           for key, row, col in (('ixx', 0, 0), ('ixy', 0, 1), ('ixz', 0, 2),
                                                 ('iyy', 1, 1), ('iyz', 1, 2), ('izz', 2, 2))})
    return parameters


def test_vertical_gravity_loads_the_prismatic_joint():
    # SEED_CASE: with gravity [0, 0, -9.81] the seed robot has g = [0, 0, -41.202, 0, 0, 0]
    parameters = parameters_of(load_model(CONFIG / 'seed_robot.yaml'))
    parameters['gravity'] = [0.0, 0.0, -9.81]
    result = symbolic.symbolic_dynamics(model_from_parameters(parameters, 'vertical'))
    assert result.gravity_vector == sp.Matrix([0, 0, sp.Rational('-41.202'), 0, 0, 0])
