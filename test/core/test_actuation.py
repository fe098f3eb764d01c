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
The drive and the load: armature, friction and a payload, against Pinocchio and closed forms.

Pinocchio gets the same chain with ``model.armature`` set and the payload appended to its
joint's body (``appendBodyToJoint``); it has no friction in its dynamics, so the friction term
is checked against its closed form viscous qd + coulomb tanh(qd / s), and tau against Pinocchio
plus that closed form.
"""

import math

from chains import assert_close, assert_matrices_match, pinocchio_model, random_chain
from inverse_dynamics import (
    ConfigError, gravity_vector, inverse_dynamics, inverse_dynamics_batch, load_model,
    mass_and_coriolis, mass_matrix, model_from_parameters, model_to_parameters)
from inverse_dynamics.mathematics.dynamics import friction_vector
from inverse_dynamics.mathematics.model import rpy_to_matrix
import numpy as np
import pinocchio as pin
import pytest
import seed_case


def actuated(model, rng, friction=True):
    """Return ``model`` with random armature, friction and a payload, and their values."""
    tree = model_to_parameters(model)
    values = {'armature': rng.uniform(0.0, 0.5, model.dof),
              'viscous': rng.uniform(0.0, 2.0, model.dof) if friction else np.zeros(model.dof),
              'coulomb': rng.uniform(0.0, 3.0, model.dof) if friction else np.zeros(model.dof),
              'smoothing': rng.uniform(0.005, 0.5, model.dof)}
    for index, name in enumerate(model.joint_names):
        tree[name]['armature'] = float(values['armature'][index])
        tree[name]['friction'] = {'viscous': float(values['viscous'][index]),
                                  'coulomb': float(values['coulomb'][index]),
                                  'smoothing_velocity': float(values['smoothing'][index])}
    moments = rng.uniform(0.001, 0.05, 3)
    rotation = rpy_to_matrix(rng.uniform(-math.pi, math.pi, 3))
    inertia = rotation @ np.diag(moments + moments.sum() / 2) @ rotation.T
    joint = int(rng.integers(model.dof))
    tree['payload'] = {'mass': float(rng.uniform(0.1, 3.0)),
                       'com': rng.uniform(-0.2, 0.2, 3).tolist(),
                       'inertia': dict(zip(('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz'),
                                           inertia[np.triu_indices(3)].tolist())),
                       'joint': model.joint_names[joint]}
    return model_from_parameters(tree, 'actuated'), values, tree['payload']


def pinocchio_actuated(model, values, payload):
    chain = pinocchio_model(model)  # the rigid links (no payload, no armature)
    chain.armature = values['armature']
    inertia = payload['inertia']
    tensor = np.array([[inertia['ixx'], inertia['ixy'], inertia['ixz']],
                       [inertia['ixy'], inertia['iyy'], inertia['iyz']],
                       [inertia['ixz'], inertia['iyz'], inertia['izz']]])
    chain.appendBodyToJoint(chain.getJointId(payload['joint']),
                            pin.Inertia(payload['mass'], np.array(payload['com']), tensor),
                            pin.SE3.Identity())
    return chain


def closed_form_friction(values, qd):
    return values['viscous'] * qd + values['coulomb'] * np.tanh(qd / values['smoothing'])


@pytest.mark.parametrize('seed_value', range(120))
def test_armature_and_payload_match_pinocchio(seed_value):
    rng = np.random.default_rng(7000 + seed_value)
    rigid = random_chain(rng, dof=2 + seed_value % 7)
    model, values, payload = actuated(rigid, rng)
    chain = pinocchio_actuated(rigid, values, payload)
    data = chain.createData()
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
        assert_matrices_match(model, chain, data, q, qd)
        rigid_tau = pin.rnea(chain, data, q, qd, qdd)
        assert_close(inverse_dynamics(model, q, qd, qdd, include_friction=False), rigid_tau)
        assert_close(inverse_dynamics(model, q, qd, qdd),
                     rigid_tau + closed_form_friction(values, qd))


def test_friction_is_its_closed_form_with_the_sign_of_the_velocity():
    rng = np.random.default_rng(3)
    model, values, _ = actuated(random_chain(rng, dof=5), rng)
    for qd in (rng.uniform(-3, 3, 5), np.zeros(5), np.full(5, 1e-4), np.full(5, -50.0)):
        friction = friction_vector(model, qd)
        np.testing.assert_allclose(friction, closed_form_friction(values, qd), rtol=1e-14,
                                   atol=1e-15)
        assert np.all(friction * qd >= 0)  # what the drive adds: never against the motion
    # Far beyond the smoothing velocity, the Coulomb term is the constant coulomb.
    fast = friction_vector(model, np.full(5, 100.0))
    np.testing.assert_allclose(fast - 100.0 * values['viscous'], values['coulomb'], rtol=1e-12)


def test_friction_enters_tau_but_not_M_C_or_g():
    rng = np.random.default_rng(4)
    rigid = random_chain(rng, dof=4)
    model, values, _ = actuated(rigid, rng)
    frictionless, _, _ = actuated(rigid, np.random.default_rng(4 + 0), friction=False)
    q, qd, qdd = rng.uniform(-1, 1, (3, 4))
    mass, coriolis = mass_and_coriolis(model, q, qd)
    assert_close(inverse_dynamics(model, q, qd, qdd),
                 mass @ qdd + coriolis @ qd + gravity_vector(model, q)
                 + friction_vector(model, qd), rtol=1e-12)
    batch = inverse_dynamics_batch(model, q[None], qd[None], qdd[None])[0]
    np.testing.assert_array_equal(batch, inverse_dynamics(model, q, qd, qdd))
    batch = inverse_dynamics_batch(model, q[None], qd[None], qdd[None], include_friction=False)
    np.testing.assert_array_equal(batch[0], inverse_dynamics(model, q, qd, qdd,
                                                             include_friction=False))
    assert frictionless.joints[0].viscous_friction == 0.0


def test_the_seed_robot_with_everything_zero_is_unchanged():
    seed = load_model(seed_case.SEED_FILE)
    tree = model_to_parameters(seed)
    for name in seed.joint_names:
        tree[name].update({'armature': 0.0, 'friction': {'viscous': 0.0, 'coulomb': 0.0}})
    tree['payload'] = {'mass': 0.0}
    zero = model_from_parameters(tree)
    assert zero.payload is None
    for model in (seed, zero):
        np.testing.assert_allclose(inverse_dynamics(model, seed_case.Q, seed_case.QD,
                                                    seed_case.QDD), seed_case.TAU, atol=1e-9,
                                   rtol=0)
        np.testing.assert_allclose(mass_matrix(model, seed_case.Q)[0, :2],
                                   [seed_case.M11, seed_case.M12], atol=1e-9, rtol=0)


def test_armature_adds_to_the_diagonal_and_a_payload_to_its_link():
    seed = load_model(seed_case.SEED_FILE)
    tree = model_to_parameters(seed)
    tree['joint6']['armature'] = 0.25
    heavier = model_from_parameters(tree)
    difference = mass_matrix(heavier, seed_case.Q) - mass_matrix(seed, seed_case.Q)
    np.testing.assert_allclose(difference, np.diag([0, 0, 0, 0, 0, 0.25]), atol=1e-15)
    # A point payload on the last link at its CoM is the same as a heavier last link.
    tree = model_to_parameters(seed)
    tree['payload'] = {'mass': 1.2, 'com': seed.joints[-1].com.tolist()}
    loaded = model_from_parameters(tree)
    tree = model_to_parameters(seed)
    tree['joint6']['mass'] += 1.2
    np.testing.assert_allclose(inverse_dynamics(loaded, seed_case.Q, seed_case.QD, seed_case.QDD),
                               inverse_dynamics(model_from_parameters(tree), seed_case.Q,
                                                seed_case.QD, seed_case.QDD), atol=1e-12)


def test_actuated_model_round_trips_through_its_parameters():
    rng = np.random.default_rng(5)
    model, _, _ = actuated(random_chain(rng, dof=3), rng)
    again = model_from_parameters(model_to_parameters(model))
    assert model_to_parameters(again) == model_to_parameters(model)
    q, qd, qdd = rng.uniform(-1, 1, (3, 3))
    np.testing.assert_array_equal(inverse_dynamics(again, q, qd, qdd),
                                  inverse_dynamics(model, q, qd, qdd))


BASE = {'joints': ['a', 'b'], 'a': {'type': 'revolute', 'axis': [0.0, 0.0, 1.0], 'mass': 1.0},
        'b': {'type': 'prismatic', 'axis': [1.0, 0.0, 0.0], 'mass': 0.5}}


def _with(**changes):
    tree = {key: (dict(value) if isinstance(value, dict) else value)
            for key, value in BASE.items()}
    for dotted, value in changes.items():
        *path, last = dotted.split('__')
        node = tree
        for key in path:
            node = node.setdefault(key, {})
        node[last] = value
    return tree


BAD = [
    ('negative armature', _with(a__armature=-0.1), 'a.armature: must be >= 0, got -0.1'),
    ('armature not a number', _with(a__armature='big'), 'a.armature: must be a number'),
    ('negative viscous', _with(b__friction__viscous=-2.0),
     'b.friction.viscous: must be >= 0, got -2.0'),
    ('negative coulomb', _with(a__friction__coulomb=-1.0),
     'a.friction.coulomb: must be >= 0, got -1.0'),
    ('zero smoothing', _with(a__friction__smoothing_velocity=0.0),
     'a.friction.smoothing_velocity: must be > 0, got 0.0'),
    ('infinite viscous', _with(a__friction__viscous=math.inf),
     'a.friction.viscous: must be finite, got inf'),
    ('unknown friction key', _with(a__friction__stiction=1.0),
     'a.friction.stiction: unknown parameter; a joint takes'),
    ('negative payload mass', _with(payload__mass=-1.0),
     'payload.mass: must be >= 0 (0 for a massless link), got -1.0'),
    ('payload inertia not PSD', _with(payload__mass=1.0, payload__inertia={
        'ixx': 1.0, 'iyy': 1.0, 'izz': 1.0, 'ixy': 2.0}),
     'payload.inertia: must be positive semi-definite'),
    ('massless payload with inertia', _with(payload__inertia={'izz': 0.1}),
     'payload.inertia: must be zero for a massless link'),
    ('non-finite payload com', _with(payload__mass=1.0, payload__com=[0.0, math.nan, 0.0]),
     'payload.com: must be finite, got nan'),
    ('payload on an unknown joint', _with(payload__mass=1.0, payload__joint='wrist'),
     "payload.joint: 'wrist' is not a joint or link of the chain (one of a, b)"),
    ('payload on the base', _with(payload__mass=1.0, payload__joint='base'),
     "payload.joint: 'base' is not a joint or link of the chain"),
    ('unknown payload key', _with(payload__colour='red'),
     'payload.colour: unknown parameter; the payload takes mass, com, joint and inertia.'),
    ('a joint called payload', dict(_with(), joints=['a', 'payload']),
     "joints: 'payload' is a reserved parameter name"),
]


@pytest.mark.parametrize('tree, message', [case[1:] for case in BAD],
                         ids=[case[0] for case in BAD])
def test_bad_drive_and_payload_values_are_refused_with_their_message(tree, message):
    with pytest.raises(ConfigError) as raised:
        model_from_parameters(tree, 'robot.yaml')
    assert str(raised.value).startswith('robot.yaml: ')
    assert message in str(raised.value)


def test_the_four_terms_sum_to_tau_and_are_each_their_own_reference():
    rng = np.random.default_rng(21)
    model, values, _ = actuated(random_chain(rng, dof=6), rng)
    q, qd, qdd = rng.uniform(-2, 2, (3, 40, 6))
    from inverse_dynamics.mathematics.dynamics import inverse_dynamics_terms_batch
    terms = inverse_dynamics_terms_batch(model, q, qd, qdd)
    total = sum(terms.values())
    assert_close(total, inverse_dynamics_batch(model, q, qd, qdd), rtol=1e-12)
    for k in range(0, 40, 7):
        mass, coriolis = mass_and_coriolis(model, q[k], qd[k])
        assert_close(terms['inertial'][k], mass @ qdd[k], rtol=1e-12)
        assert_close(terms['coriolis'][k], coriolis @ qd[k], rtol=1e-12)
        assert_close(terms['gravity'][k], gravity_vector(model, q[k]), rtol=1e-12)
        np.testing.assert_allclose(terms['friction'][k], closed_form_friction(values, qd[k]),
                                   rtol=1e-14, atol=1e-15)
