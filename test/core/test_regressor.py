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

"""The torque regressor against the RNEA, Pinocchio's regressor and closed forms."""

import math
from pathlib import Path
import re

from inverse_dynamics import ConfigError, inverse_dynamics, load_model, model_from_parameters
from inverse_dynamics.model import rpy_to_matrix
from inverse_dynamics.regressor import (
    model_from_parameter_vector,
    model_to_parameter_vector,
    parameter_count,
    parameter_names,
    torque_regressor,
    torque_regressor_batch,
)
import numpy as np
import pinocchio as pin
import pytest

CONFIG = Path(__file__).resolve().parents[2] / 'config'
SHIPPED = ('seed_robot.yaml', 'seed_robot_rigid.yaml', 'planar_2r.yaml')


def _flatten(tree, prefix=''):
    flat = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def _joint(kind, axis, mass, com, inertia=(0, 0, 0, 0, 0, 0), xyz=(0, 0, 0), rpy=(0, 0, 0)):
    return {'type': kind, 'axis': [float(v) for v in axis], 'mass': float(mass),
            'com': [float(v) for v in com], 'origin_xyz': [float(v) for v in xyz],
            'origin_rpy': [float(v) for v in rpy],
            'inertia': dict(zip(('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz'),
                                (float(v) for v in inertia)))}


def _model(joints, gravity=(0.0, 0.0, -9.81)):
    tree = {'joints': [f'j{index}' for index in range(len(joints))],
            'gravity': [float(v) for v in gravity]}
    tree.update({f'j{index}': joint for index, joint in enumerate(joints)})
    return model_from_parameters(_flatten(tree), 'test')


def random_chain(rng, dof, massless=0.0):
    """
    Return a random serial chain: mixed joints, random axes and origins, dense inertias.

    :param rng: the random generator.
    :param dof: the number of joints.
    :param massless: the probability of a massless link (no mass, CoM or inertia).
    :return: a RobotModel; some joints have an effort limit.
    """
    joints = []
    for _ in range(dof):
        principal = rng.uniform(0.05, 0.6, 3) ** 2
        mass = rng.uniform(0.1, 5.0)
        # principal moments of a box with these squared half-sizes: always physical
        moments = mass / 3 * np.array([principal[1] + principal[2], principal[0] + principal[2],
                                       principal[0] + principal[1]])
        rotation = rpy_to_matrix(rng.uniform(-math.pi, math.pi, 3))
        inertia = rotation @ np.diag(moments) @ rotation.T
        com = rng.uniform(-0.3, 0.3, 3)
        if rng.random() < massless:
            mass, com, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        joint = _joint(
            'prismatic' if rng.random() < 0.3 else 'revolute',
            rng.normal(size=3) * rng.uniform(0.5, 2.0), mass, com,
            inertia[np.triu_indices(3)], rng.uniform(-0.5, 0.5, 3),
            rng.uniform(-math.pi, math.pi, 3))
        if rng.random() < 0.5:
            joint['effort_limit'] = float(rng.uniform(1.0, 100.0))
        joints.append(joint)
    return _model(joints, gravity=rng.normal(size=3) * 5.0)


def pinocchio_model(model):
    """Return the same chain as a Pinocchio model, built from the same numbers."""
    chain = pin.Model()
    parent = 0
    for joint in model.joints:
        kind = (pin.JointModelPrismaticUnaligned if joint.is_prismatic
                else pin.JointModelRevoluteUnaligned)
        parent = chain.addJoint(parent, kind(joint.axis),
                                pin.SE3(rpy_to_matrix(joint.origin_rpy), joint.origin_xyz),
                                joint.name)
        chain.appendBodyToJoint(parent, pin.Inertia(joint.mass, joint.com, joint.inertia),
                                pin.SE3.Identity())
    chain.gravity.linear = model.gravity
    return chain


def assert_close(actual, expected, rtol):
    """Assert agreement to rtol relative to max(1, the largest entry of the reference)."""
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


def random_actuators(rng, dof):
    """Return positive armature, viscous and Coulomb values and smoothing velocities."""
    return (rng.uniform(0.0, 0.5, dof), rng.uniform(0.0, 2.0, dof), rng.uniform(0.0, 3.0, dof),
            rng.uniform(0.005, 0.5, dof))


@pytest.fixture(scope='module')
def planar():
    return load_model(CONFIG / 'planar_2r.yaml')


@pytest.mark.parametrize('seed_value', range(120))
def test_regressor_times_parameters_is_the_rnea(seed_value):
    rng = np.random.default_rng(3000 + seed_value)
    model = random_chain(rng, dof=2 + seed_value % 7, massless=0.1)
    pi = model_to_parameter_vector(model)
    armature, viscous, coulomb, smoothing = random_actuators(rng, model.dof)
    pi_actuated = model_to_parameter_vector(model, armature, viscous, coulomb)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
        tau = inverse_dynamics(model, q, qd, qdd)
        assert_close(torque_regressor(model, q, qd, qdd) @ pi, tau, rtol=1e-12)
        expected = tau + armature * qdd + viscous * qd + coulomb * np.tanh(qd / smoothing)
        regressor = torque_regressor(model, q, qd, qdd, smoothing_velocity=smoothing)
        assert_close(regressor @ pi_actuated, expected, rtol=1e-12)


@pytest.mark.parametrize('name', SHIPPED)
def test_regressor_times_parameters_is_the_rnea_on_the_shipped_robots(name):
    model = load_model(CONFIG / name)
    pi = model_to_parameter_vector(model)
    rng = np.random.default_rng(17)
    for _ in range(20):
        q, qd, qdd = rng.uniform(-3, 3, (3, model.dof))
        assert_close(torque_regressor(model, q, qd, qdd) @ pi,
                     inverse_dynamics(model, q, qd, qdd), rtol=1e-12)


@pytest.mark.parametrize('seed_value', range(120))
def test_link_columns_match_pinocchio(seed_value):
    rng = np.random.default_rng(4000 + seed_value)
    model = random_chain(rng, dof=2 + seed_value % 7)
    links = 10 * model.dof
    chain = pinocchio_model(model)
    data = chain.createData()
    pi = model_to_parameter_vector(model)
    assert_close(pi[:links], np.concatenate(
        [chain.inertias[index].toDynamicParameters() for index in range(1, chain.njoints)]),
        rtol=1e-12)
    np.testing.assert_array_equal(pi[links:], 0.0)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
        assert_close(torque_regressor(model, q, qd, qdd)[:, :links],
                     pin.computeJointTorqueRegressor(chain, data, q, qd, qdd), rtol=1e-9)


def test_actuator_columns_are_acceleration_velocity_and_smoothed_sign():
    rng = np.random.default_rng(19)
    model = random_chain(rng, dof=5)
    q, qd, qdd = rng.uniform(-2, 2, (3, 5))
    qd[0] = 0.0
    qd[1] = 0.003  # inside the default smoothing band, where tanh is not yet +-1
    smoothing = random_actuators(rng, 5)[3]
    for argument, velocity in ((None, np.full(5, 0.01)), (smoothing, smoothing)):
        actuators = torque_regressor(model, q, qd, qdd, smoothing_velocity=argument)[:, 50:]
        expected = np.zeros((5, 5, 3))  # row, joint, (armature, viscous, coulomb)
        expected[range(5), range(5)] = np.column_stack([qdd, qd, np.tanh(qd / velocity)])
        np.testing.assert_allclose(actuators, expected.reshape(5, 15), rtol=1e-15, atol=0)
    assert torque_regressor(model, q, qd, qdd)[1, 50 + 3 + 2] == pytest.approx(
        math.tanh(0.3), rel=1e-15)


def test_batch_equals_single_calls():
    rng = np.random.default_rng(23)
    model = random_chain(rng, dof=7)
    q, qd, qdd = rng.uniform(-2, 2, (3, 40, 7))
    smoothing = random_actuators(rng, 7)[3]
    for argument in (None, smoothing):
        batch = torque_regressor_batch(model, q, qd, qdd, smoothing_velocity=argument)
        assert batch.shape == (40, 7, parameter_count(model))
        single = np.array([torque_regressor(model, *sample, smoothing_velocity=argument)
                           for sample in zip(q, qd, qdd)])
        np.testing.assert_array_equal(batch, single)


def test_stacked_batch_lines_up_with_the_batch_efforts():
    rng = np.random.default_rng(29)
    model = random_chain(rng, dof=6)
    q, qd, qdd = rng.uniform(-2, 2, (3, 30, 6))
    regressor = torque_regressor_batch(model, q, qd, qdd)
    stacked = regressor.reshape(-1, parameter_count(model))
    assert np.shares_memory(stacked, regressor)
    expected = np.array([inverse_dynamics(model, *sample) for sample in zip(q, qd, qdd)])
    assert_close(stacked @ model_to_parameter_vector(model), expected.reshape(-1), rtol=1e-12)


def test_parameter_names_label_the_columns(planar):
    names = parameter_names(planar)
    assert len(names) == parameter_count(planar) == torque_regressor(
        planar, [0.1, 0.2], [0.3, 0.4], [0.5, 0.6]).shape[1]
    assert names[:10] == ('shoulder.m', 'shoulder.mcx', 'shoulder.mcy', 'shoulder.mcz',
                          'shoulder.ixx', 'shoulder.ixy', 'shoulder.iyy', 'shoulder.ixz',
                          'shoulder.iyz', 'shoulder.izz')
    assert names[10:20] == tuple(name.replace('shoulder', 'elbow') for name in names[:10])
    assert names[20:] == ('shoulder.armature', 'shoulder.viscous', 'shoulder.coulomb',
                          'elbow.armature', 'elbow.viscous', 'elbow.coulomb')
    values = dict(zip(names, model_to_parameter_vector(planar, armature=[0.5, 0.25])))
    elbow = planar.joints[1]
    assert values['elbow.m'] == elbow.mass
    assert values['elbow.mcx'] == elbow.mass * elbow.com[0]
    assert values['elbow.izz'] == pytest.approx(
        elbow.inertia[2, 2] + elbow.mass * (elbow.com[0] ** 2 + elbow.com[1] ** 2), rel=1e-15)
    assert values['elbow.armature'] == 0.25


def test_planar_2r_has_eleven_base_parameters(planar):
    # Base parameters (Khalil and Dombre 2002): link 1 only turns about z, so of its
    # parameters only ZZ1 (merged with the shoulder's armature), MX1 and MY1 act, and link 2's
    # mass regroups into them as ZZ1R = ZZ1 + m2 l1^2, MX1R = MX1 + m2 l1; link 2 keeps ZZ2,
    # MX2, MY2 (about its origin). With the other five actuator parameters: 11 of 26.
    names = parameter_names(planar)
    column = {name: index for index, name in enumerate(names)}
    rng = np.random.default_rng(31)
    q, qd, qdd = rng.uniform(-3, 3, (3, 200, 2))
    stacked = torque_regressor_batch(planar, q, qd, qdd).reshape(-1, len(names))
    assert np.linalg.matrix_rank(stacked) == 11
    np.testing.assert_array_equal(stacked[:, column['shoulder.armature']],
                                  stacked[:, column['shoulder.izz']])
    link1 = planar.joints[1].origin_xyz[0]
    assert_close(stacked[:, column['elbow.m']],
                 link1 * stacked[:, column['shoulder.mcx']]
                 + link1 ** 2 * stacked[:, column['shoulder.izz']], rtol=1e-12)


def assert_same_links(actual, expected):
    """Assert the same kinematics and the same inertial values to 1e-12."""
    assert actual.joint_names == expected.joint_names
    np.testing.assert_array_equal(actual.gravity, expected.gravity)
    for new, old in zip(actual.joints, expected.joints):
        assert new.joint_type == old.joint_type
        assert new.effort_limit == old.effort_limit
        np.testing.assert_array_equal(new.origin_xyz, old.origin_xyz)
        np.testing.assert_array_equal(new.origin_rpy, old.origin_rpy)
        # the model normalizes the axis again: one rounding
        np.testing.assert_allclose(new.axis, old.axis, rtol=0, atol=4e-16)
        assert new.mass == pytest.approx(old.mass, rel=1e-12, abs=1e-12)
        assert_close(new.com, old.com, rtol=1e-12)
        assert_close(new.inertia, old.inertia, rtol=1e-12)


@pytest.mark.parametrize('seed_value', range(30))
def test_parameter_vector_round_trips(seed_value):
    rng = np.random.default_rng(6000 + seed_value)
    model = random_chain(rng, dof=2 + seed_value % 7, massless=0.2)
    armature, viscous, coulomb, _ = random_actuators(rng, model.dof)
    pi = model_to_parameter_vector(model, armature, viscous, coulomb)
    back = model_from_parameter_vector(model, pi)
    assert back.model.source == 'parameter vector'
    assert_same_links(back.model, model)
    np.testing.assert_array_equal(back.armature, armature)
    np.testing.assert_array_equal(back.viscous, viscous)
    np.testing.assert_array_equal(back.coulomb, coulomb)
    assert_close(model_to_parameter_vector(back.model, armature, viscous, coulomb), pi,
                 rtol=1e-12)
    q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
    assert_close(inverse_dynamics(back.model, q, qd, qdd), inverse_dynamics(model, q, qd, qdd),
                 rtol=1e-12)


@pytest.mark.parametrize('name', SHIPPED)
def test_parameter_vector_round_trips_on_the_shipped_robots(name):
    model = load_model(CONFIG / name)
    back = model_from_parameter_vector(model, model_to_parameter_vector(model))
    assert_same_links(back.model, model)
    for values in back[1:]:
        np.testing.assert_array_equal(values, 0.0)


def test_massless_link_comes_back_with_its_centre_of_mass_at_the_origin(planar):
    # The CoM of a massless link means nothing (h = m c = 0), so the vector cannot carry it.
    pi = model_to_parameter_vector(planar)
    pi[10:20] = 0.0
    elbow = model_from_parameter_vector(planar, pi).model.joints[1]
    assert elbow.mass == 0.0
    np.testing.assert_array_equal(elbow.com, 0.0)
    np.testing.assert_array_equal(elbow.inertia, 0.0)


# planar_2r.yaml: shoulder pi[0:10], elbow pi[10:20] (m 1.5, mcx 0.6, iyy, izz 0.32 about the
# origin), actuators pi[20:26].
@pytest.mark.parametrize('entries, message', [
    ({10: -1.5}, 'elbow.mass: must be >= 0 (0 for a massless link), got -1.5'),
    ({10: math.nan}, 'elbow.mass: must be finite, got nan'),
    # c = 0.9 / 1.5 = 0.6 m: iyy about the CoM 0.32 - 1.5 * 0.36 < 0
    ({11: 0.9}, 'elbow.inertia: must be positive semi-definite'),
    ({16: 0.2}, 'elbow.inertia: must be positive semi-definite'),
    ({10: 0.0, 11: 0.0}, 'elbow.inertia: must be zero for a massless link'),
    ({10: 0.0}, 'elbow.mcx, .mcy, .mcz: must be zero for a massless link (m = 0), got [0.6'),
    ({20: -0.01}, 'shoulder.armature: must be finite and >= 0, got -0.01'),
    ({21: math.inf}, 'shoulder.viscous: must be finite and >= 0, got inf'),
    ({24: -0.5}, 'elbow.viscous: must be finite and >= 0, got -0.5'),
    ({25: math.nan}, 'elbow.coulomb: must be finite and >= 0, got nan'),
])
def test_inconsistent_parameter_vector_raises_naming_link_and_reason(planar, entries, message):
    pi = model_to_parameter_vector(planar)
    for index, value in entries.items():
        pi[index] = value
    with pytest.raises(ConfigError, match=f'^parameter vector: {re.escape(message)}'):
        model_from_parameter_vector(planar, pi)


_TWO = np.zeros(2)


@pytest.mark.parametrize('call, message', [
    (lambda model: torque_regressor(model, [0.0], _TWO, _TWO), 'q: expected 2 values'),
    (lambda model: torque_regressor(model, _TWO, np.zeros(3), _TWO), 'qd: expected 2 values'),
    (lambda model: torque_regressor(model, _TWO, _TWO, np.zeros((2, 1))),
     'qdd: expected 2 values'),
    (lambda model: torque_regressor(model, _TWO, _TWO, _TWO, smoothing_velocity=[0.01]),
     'smoothing_velocity: expected 2 values'),
    (lambda model: torque_regressor(model, _TWO, _TWO, _TWO, smoothing_velocity=[0.01, 0.0]),
     'smoothing_velocity: must be finite and > 0'),
    (lambda model: torque_regressor_batch(model, _TWO, _TWO, _TWO),
     'q: expected shape (samples, 2)'),
    (lambda model: torque_regressor_batch(model, np.zeros((4, 2)), np.zeros((4, 3)),
                                          np.zeros((4, 2))), 'qd: expected shape (samples, 2)'),
    (lambda model: torque_regressor_batch(model, np.zeros((4, 2)), np.zeros((4, 2)),
                                          np.zeros((3, 2))), 'q, qd, qdd: shapes differ'),
    (lambda model: torque_regressor_batch(model, np.zeros((4, 2)), np.zeros((4, 2)),
                                          np.zeros((4, 2)), smoothing_velocity=[-1.0, 1.0]),
     'smoothing_velocity: must be finite and > 0'),
    (lambda model: model_to_parameter_vector(model, armature=[1.0]), 'armature: expected 2'),
    (lambda model: model_to_parameter_vector(model, viscous=np.zeros((2, 2))),
     'viscous: expected 2'),
    (lambda model: model_to_parameter_vector(model, coulomb=[1.0, 2.0, 3.0]),
     'coulomb: expected 2'),
    (lambda model: model_from_parameter_vector(model, np.zeros(25)),
     'pi: expected 26 values'),
])
def test_wrong_arguments_raise_value_error_naming_the_argument(planar, call, message):
    with pytest.raises(ValueError, match=f'^{re.escape(message)}') as raised:
        call(planar)
    assert not isinstance(raised.value, ConfigError)
