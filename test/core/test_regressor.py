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
import re

from chains import assert_close, chain_model, joint as chain_joint, pinocchio_model
from inverse_dynamics import (
    ConfigError, inverse_dynamics, load_model, model_from_parameters, model_to_parameters)
from inverse_dynamics.mathematics import regressor as regressor_module
from inverse_dynamics.mathematics.model import combine_bodies, rpy_to_matrix, with_payload
from inverse_dynamics.mathematics.regressor import (
    link_bodies, model_from_parameter_vector, model_to_parameter_vector, parameter_count,
    parameter_names, torque_regressor, torque_regressor_batch)
import numpy as np
import pinocchio as pin
import pytest
from support import CONFIG

SHIPPED = ('seed_robot.yaml', 'seed_robot_rigid.yaml', 'planar_2r.yaml')


def _random_inertia(rng, mass):
    principal = rng.uniform(0.05, 0.6, 3) ** 2
    # principal moments of a box with these squared half-sizes: always physical
    moments = mass / 3 * np.array([principal[1] + principal[2], principal[0] + principal[2],
                                   principal[0] + principal[1]])
    rotation = rpy_to_matrix(rng.uniform(-math.pi, math.pi, 3))
    return rotation @ np.diag(moments) @ rotation.T


def random_chain(rng, dof, massless=0.0, drives=False, payload=False):
    """
    Return a random serial chain: mixed joints, random axes and origins, dense inertias.

    :param rng: the random generator.
    :param dof: the number of joints.
    :param massless: the probability of a massless link (no mass, CoM or inertia).
    :param drives: give every joint random armature, friction and smoothing velocity.
    :param payload: give a random link a random payload.
    :return: a RobotModel; some joints have an effort limit.
    """
    joints = []
    for _ in range(dof):
        mass = rng.uniform(0.1, 5.0)
        inertia = _random_inertia(rng, mass)
        com = rng.uniform(-0.3, 0.3, 3)
        if rng.random() < massless:
            mass, com, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        joint = chain_joint(
            'prismatic' if rng.random() < 0.3 else 'revolute',
            rng.normal(size=3) * rng.uniform(0.5, 2.0), mass, com,
            inertia[np.triu_indices(3)], rng.uniform(-0.5, 0.5, 3),
            rng.uniform(-math.pi, math.pi, 3))
        if rng.random() < 0.5:
            joint['effort_limit'] = float(rng.uniform(1.0, 100.0))
        if drives:
            joint['armature'] = float(rng.uniform(0.0, 0.5))
            joint['friction'] = {'viscous': float(rng.uniform(0.0, 2.0)),
                                 'coulomb': float(rng.uniform(0.0, 3.0)),
                                 'smoothing_velocity': float(rng.uniform(0.005, 0.5))}
        joints.append(joint)
    extra = None
    if payload:
        mass = rng.uniform(0.1, 3.0)
        extra = {'mass': float(mass), 'com': rng.uniform(-0.2, 0.2, 3).tolist(),
                 'inertia': dict(zip(('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz'),
                                     _random_inertia(rng, mass)[np.triu_indices(3)].tolist())),
                 'joint': f'j{rng.integers(dof)}'}
    return chain_model(joints, gravity=rng.normal(size=3) * 5.0, payload=extra)


def drive_values(model):
    """Return the model's armature, viscous and Coulomb values and smoothing velocities."""
    return tuple(np.array([getattr(joint, name) for joint in model.joints]) for name in (
        'armature', 'viscous_friction', 'coulomb_friction', 'smoothing_velocity'))


def with_drives(model, armature=None, viscous=None, coulomb=None, smoothing=None):
    """Return ``model`` with the given drive values (None: keep the model's)."""
    tree = model_to_parameters(model)
    for index, name in enumerate(model.joint_names):
        entry = tree[name]
        friction = entry.setdefault('friction', {})
        for values, place, key in ((armature, entry, 'armature'),
                                   (viscous, friction, 'viscous'),
                                   (coulomb, friction, 'coulomb'),
                                   (smoothing, friction, 'smoothing_velocity')):
            if values is not None:
                place[key] = float(values[index])
    return model_from_parameters(tree, model.source)


@pytest.fixture(scope='module')
def planar():
    return load_model(CONFIG / 'planar_2r.yaml')


@pytest.mark.parametrize('seed_value', range(120))
def test_regressor_times_parameters_is_the_rnea(seed_value):
    rng = np.random.default_rng(3000 + seed_value)
    model = random_chain(rng, dof=2 + seed_value % 7, massless=0.1)
    actuated = random_chain(rng, dof=2 + seed_value % 7, massless=0.1, drives=True,
                            payload=seed_value % 2 == 0)
    for robot in (model, actuated):
        pi = model_to_parameter_vector(robot)
        for _ in range(3):
            q, qd, qdd = rng.uniform(-2, 2, (3, robot.dof))
            assert_close(torque_regressor(robot, q, qd, qdd) @ pi,
                         inverse_dynamics(robot, q, qd, qdd), rtol=1e-12)


def test_regressor_times_parameters_is_the_rnea_with_armature_friction_and_payload():
    # The RNEA (armature, friction and payload included) against Y pi, with every one of the
    # three present and each of them making a difference that the test would see.
    rng = np.random.default_rng(41)
    for dof in range(2, 9):
        model = random_chain(rng, dof=dof, drives=True, payload=True)
        bare = with_drives(model, np.zeros(dof), np.zeros(dof), np.zeros(dof))
        pi = model_to_parameter_vector(model)
        armature, viscous, coulomb, smoothing = drive_values(model)
        for _ in range(5):
            q, qd, qdd = rng.uniform(-2, 2, (3, dof))
            qd[0] = 0.3 * smoothing[0]  # inside the tanh's band
            tau = inverse_dynamics(model, q, qd, qdd)
            drives = armature * qdd + viscous * qd + coulomb * np.tanh(qd / smoothing)
            assert_close(inverse_dynamics(bare, q, qd, qdd) + drives, tau, rtol=1e-12)
            assert np.abs(drives).max() > 0.1
            assert_close(torque_regressor(model, q, qd, qdd) @ pi, tau, rtol=1e-12)
            # the payload is in the link columns: without it, Y pi is another robot's tau
            unloaded = model_to_parameter_vector(with_payload(model, None))
            assert np.abs(torque_regressor(model, q, qd, qdd) @ (pi - unloaded)).max() > 1e-3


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
    model = random_chain(rng, dof=2 + seed_value % 7, drives=True)
    links = 10 * model.dof
    chain = pinocchio_model(model)
    data = chain.createData()
    pi = model_to_parameter_vector(model)
    assert_close(pi[:links], np.concatenate(
        [chain.inertias[index].toDynamicParameters() for index in range(1, chain.njoints)]),
        rtol=1e-12)
    np.testing.assert_array_equal(pi[links:].reshape(-1, 3),
                                  np.column_stack(drive_values(model)[:3]))
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
        assert_close(torque_regressor(model, q, qd, qdd)[:, :links],
                     pin.computeJointTorqueRegressor(chain, data, q, qd, qdd), rtol=1e-9)


def test_actuator_columns_are_acceleration_velocity_and_smoothed_sign():
    rng = np.random.default_rng(19)
    model = random_chain(rng, dof=5, drives=True)
    own = drive_values(model)[3]
    q, qd, qdd = rng.uniform(-2, 2, (3, 5))
    qd[0] = 0.0
    qd[1] = 0.3 * own[1]  # inside the joint's smoothing band, where tanh is not yet +-1
    other = rng.uniform(0.005, 0.5, 5)
    for argument, velocity in ((None, own), (other, other)):
        actuators = torque_regressor(model, q, qd, qdd, smoothing_velocity=argument)[:, 50:]
        expected = np.zeros((5, 5, 3))  # row, joint, (armature, viscous, coulomb)
        expected[range(5), range(5)] = np.column_stack([qdd, qd, np.tanh(qd / velocity)])
        np.testing.assert_allclose(actuators, expected.reshape(5, 15), rtol=1e-15, atol=0)
    assert torque_regressor(model, q, qd, qdd)[1, 50 + 3 + 2] == pytest.approx(
        math.tanh(0.3), rel=1e-15)


def test_batch_equals_single_calls():
    rng = np.random.default_rng(23)
    model = random_chain(rng, dof=7, drives=True)
    q, qd, qdd = rng.uniform(-2, 2, (3, 40, 7))
    smoothing = rng.uniform(0.005, 0.5, 7)
    for argument in (None, smoothing):
        batch = torque_regressor_batch(model, q, qd, qdd, smoothing_velocity=argument)
        assert batch.shape == (40, 7, parameter_count(model))
        single = np.array([torque_regressor(model, *sample, smoothing_velocity=argument)
                           for sample in zip(q, qd, qdd)])
        np.testing.assert_array_equal(batch, single)


def test_stacked_batch_lines_up_with_the_batch_efforts():
    rng = np.random.default_rng(29)
    model = random_chain(rng, dof=6, drives=True, payload=True)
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
    values = dict(zip(names, model_to_parameter_vector(
        with_drives(planar, armature=[0.5, 0.25], coulomb=[0.0, 1.5]))))
    elbow = planar.joints[1]
    assert values['elbow.m'] == elbow.mass
    assert values['elbow.mcx'] == elbow.mass * elbow.com[0]
    assert values['elbow.izz'] == pytest.approx(
        elbow.inertia[2, 2] + elbow.mass * (elbow.com[0] ** 2 + elbow.com[1] ** 2), rel=1e-15)
    assert values['elbow.armature'] == 0.25
    assert values['elbow.coulomb'] == 1.5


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
    """Assert the same kinematics, drives and inertial values (payload merged) to 1e-12."""
    assert actual.joint_names == expected.joint_names
    np.testing.assert_array_equal(actual.gravity, expected.gravity)
    assert actual.payload is None
    for new, old, (mass, com, inertia) in zip(actual.joints, expected.joints,
                                              link_bodies(expected)):
        assert new.joint_type == old.joint_type
        assert new.effort_limit == old.effort_limit
        assert new.smoothing_velocity == old.smoothing_velocity
        assert new.armature == old.armature
        assert new.viscous_friction == old.viscous_friction
        assert new.coulomb_friction == old.coulomb_friction
        np.testing.assert_array_equal(new.origin_xyz, old.origin_xyz)
        np.testing.assert_array_equal(new.origin_rpy, old.origin_rpy)
        # the model normalizes the axis again: one rounding
        np.testing.assert_allclose(new.axis, old.axis, rtol=0, atol=4e-16)
        assert new.mass == pytest.approx(mass, rel=1e-12, abs=1e-12)
        assert_close(new.com, com, rtol=1e-12)
        assert_close(new.inertia, inertia, rtol=1e-12)


@pytest.mark.parametrize('seed_value', range(30))
def test_parameter_vector_round_trips(seed_value):
    rng = np.random.default_rng(6000 + seed_value)
    model = random_chain(rng, dof=2 + seed_value % 7, massless=0.2, drives=True,
                         payload=seed_value % 3 == 0)
    pi = model_to_parameter_vector(model)
    back = model_from_parameter_vector(model, pi)
    assert back.source == 'parameter vector'
    assert_same_links(back, model)
    assert_close(model_to_parameter_vector(back), pi, rtol=1e-12)
    q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
    assert_close(inverse_dynamics(back, q, qd, qdd), inverse_dynamics(model, q, qd, qdd),
                 rtol=1e-12)


def test_a_payload_comes_back_merged_into_its_link():
    rng = np.random.default_rng(43)
    model = random_chain(rng, dof=4, drives=True, payload=True)
    index = model.payload.joint
    back = model_from_parameter_vector(model, model_to_parameter_vector(model))
    joint = model.joints[index]
    mass, com, inertia = combine_bodies(((joint.mass, joint.com, joint.inertia),
                                         (model.payload.mass, model.payload.com,
                                          model.payload.inertia)))
    assert back.payload is None
    assert back.joints[index].mass == pytest.approx(joint.mass + model.payload.mass, rel=1e-14)
    assert_close(back.joints[index].com, com, rtol=1e-12)
    assert_close(back.joints[index].inertia, inertia, rtol=1e-12)
    assert back.joints[index].mass == pytest.approx(mass, rel=1e-14)


@pytest.mark.parametrize('name', SHIPPED)
def test_parameter_vector_round_trips_on_the_shipped_robots(name):
    model = load_model(CONFIG / name)
    back = model_from_parameter_vector(model, model_to_parameter_vector(model))
    assert_same_links(back, model)


def test_massless_link_comes_back_with_its_centre_of_mass_at_the_origin(planar):
    # The CoM of a massless link means nothing (h = m c = 0), so the vector cannot carry it.
    pi = model_to_parameter_vector(planar)
    pi[10:20] = 0.0
    elbow = model_from_parameter_vector(planar, pi).joints[1]
    assert elbow.mass == 0.0
    np.testing.assert_array_equal(elbow.com, 0.0)
    np.testing.assert_array_equal(elbow.inertia, 0.0)


# planar_2r.yaml: shoulder pi[0:10], elbow pi[10:20] (m 1.5, mcx 0.6, iyy, izz 0.32 about the
# origin), actuators pi[20:26]. Where the model has a check, the message is the model's.
@pytest.mark.parametrize('entries, message', [
    ({10: -1.5}, 'elbow.mass: must be >= 0 (0 for a massless link), got -1.5'),
    ({10: math.nan}, 'elbow.mass: must be finite, got nan'),
    # c = 0.9 / 1.5 = 0.6 m: iyy about the CoM 0.32 - 1.5 * 0.36 < 0
    ({11: 0.9}, 'elbow.inertia: must be positive semi-definite'),
    ({16: 0.2}, 'elbow.inertia: must be positive semi-definite'),
    ({10: 0.0, 11: 0.0}, 'elbow.inertia: must be zero for a massless link'),
    ({10: 0.0}, 'elbow.mcx, .mcy, .mcz: must be zero for a massless link (m = 0), got [0.6'),
    ({20: -0.01}, 'shoulder.armature: must be >= 0, got -0.01'),
    ({21: math.inf}, 'shoulder.friction.viscous: must be finite, got inf'),
    ({24: -0.5}, 'elbow.friction.viscous: must be >= 0, got -0.5'),
    ({25: math.nan}, 'elbow.friction.coulomb: must be finite, got nan'),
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
    (lambda model: model_from_parameter_vector(model, np.zeros(25)),
     'pi: expected 26 values'),
])
def test_wrong_arguments_raise_value_error_naming_the_argument(planar, call, message):
    with pytest.raises(ValueError, match=f'^{re.escape(message)}') as raised:
        call(planar)
    assert not isinstance(raised.value, ConfigError)


@pytest.fixture
def unchecked(monkeypatch):
    """Forget that the kernels were checked, and record the recompilations asked for."""
    recompiled = []
    for kernel in (regressor_module._regressor, regressor_module._regressor_batch):
        monkeypatch.setattr(kernel, 'recompile', lambda kernel=kernel: recompiled.append(kernel))
    monkeypatch.setattr(regressor_module, '_CHECKED', [])
    return recompiled


def test_kernels_that_disagree_with_the_rnea_are_recompiled(monkeypatch, unchecked):
    # What a stale disk cache would do (code compiled against an older dynamics.py): the
    # first call compares with the RNEA, recompiles once and fails if that does not help.
    wrong = regressor_module.inverse_dynamics

    def off_by_one(model, q, qd, qdd):
        return wrong(model, q, qd, qdd) + 1.0

    monkeypatch.setattr(regressor_module, 'inverse_dynamics', off_by_one)
    with pytest.raises(RuntimeError, match='disagrees with the RNEA even after recompiling'):
        torque_regressor(load_model(CONFIG / 'planar_2r.yaml'), _TWO, _TWO, _TWO)
    assert unchecked == [regressor_module._regressor, regressor_module._regressor_batch]


def test_kernels_that_agree_with_the_rnea_are_checked_once(unchecked):
    planar = load_model(CONFIG / 'planar_2r.yaml')
    torque_regressor(planar, _TWO, _TWO, _TWO)
    torque_regressor_batch(planar, np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)))
    assert unchecked == []
    assert regressor_module._CHECKED == [True]
