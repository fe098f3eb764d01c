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

"""Config validation: one table of malformed inputs, each with the message it must give."""

import copy

from inverse_dynamics import (
    ConfigError, inverse_dynamics, load_model, load_parameters_file, model_from_node_parameters,
    model_from_parameters, model_to_parameters, model_warnings)
from inverse_dynamics.mathematics.model import flatten_parameters
import numpy as np
import pytest
from support import CONFIG
import yaml

VALID = {
    'joints': ['shoulder', 'slide'],
    'gravity': [0.0, 0.0, -9.81],
    'shoulder': {
        'type': 'revolute', 'axis': [0.0, 0.0, 1.0], 'origin_xyz': [0.0, 0.0, 0.1],
        'origin_rpy': [0.0, 0.0, 0.0], 'mass': 2.0, 'com': [0.1, 0.0, 0.0],
        'inertia': {'ixx': 0.01, 'iyy': 0.02, 'izz': 0.02}, 'effort_limit': 50.0,
    },
    'slide': {'type': 'prismatic', 'axis': [1.0, 0.0, 0.0], 'mass': 1.0},
}


def _changed(path, value):
    tree = copy.deepcopy(VALID)
    *parents, last = path.split('.')
    node = tree
    for key in parents:
        node = node[key]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return tree


DELETE = object()


def _planar(**joints):
    tree = _changed('planar_inertias', True)
    for name, values in joints.items():
        tree[name].update(values)
    return tree


MALFORMED = [
    # (what, tree, expected message fragment)
    ('no joints', _changed('joints', DELETE), 'bad.yaml: joints: missing'),
    ('empty chain', _changed('joints', []), 'joints: must list at least one joint'),
    ('joints not a list', _changed('joints', 'shoulder'), 'joints: must be a list'),
    ('duplicate joint', _changed('joints', ['shoulder', 'shoulder']),
     'duplicate joint names: shoulder'),
    ('bad joint name', _changed('joints', ['shoulder', 'slide', 'wrist-1']),
     'joint names must be letters, digits and underscores'),
    ('reserved name', _changed('joints', ['gravity']), "'gravity' is a reserved parameter"),
    ('name of the QoS overrides', _changed('joints', ['qos_overrides']),
     "'qos_overrides' is a reserved parameter"),
    ('listed joint without data', _changed('joints', ['shoulder', 'slide', 'elbow']),
     'elbow.type: missing (required)'),
    ('unknown top-level key', _changed('gravty', [0.0, 0.0, -9.81]),
     'gravty: unknown parameter'),
    ('unknown joint key', _changed('shoulder.masss', 2.0),
     'shoulder.masss: unknown parameter; a joint takes'),
    ('unknown inertia key', _changed('shoulder.inertia.izx', 0.0),
     'shoulder.inertia.izx: unknown parameter'),
    ('missing mass', _changed('slide.mass', DELETE), 'slide.mass: missing (required)'),
    ('missing axis', _changed('slide.axis', DELETE), 'slide.axis: missing (required)'),
    ('bad type', _changed('slide.type', 'spherical'),
     "slide.type: must be one of revolute, prismatic, got 'spherical'"),
    ('negative mass', _changed('shoulder.mass', -1.0), 'shoulder.mass: must be >= 0'),
    ('mass is a string', _changed('shoulder.mass', 'heavy'),
     "shoulder.mass: must be a number, got 'heavy'"),
    ('mass is a bool', _changed('shoulder.mass', True), 'shoulder.mass: must be a number'),
    ('non-finite mass', _changed('shoulder.mass', float('nan')),
     'shoulder.mass: must be finite, got nan'),
    ('infinite inertia', _changed('shoulder.inertia.izz', float('inf')),
     'shoulder.inertia.izz: must be finite'),
    ('zero axis', _changed('shoulder.axis', [0.0, 0.0, 0.0]),
     'shoulder.axis: must be a non-zero vector'),
    ('short axis', _changed('shoulder.axis', [0.0, 1.0]),
     'shoulder.axis: must be a list of 3 numbers, got 2'),
    ('axis not a list', _changed('shoulder.axis', 1.0),
     'shoulder.axis: must be a list of 3 numbers'),
    ('gravity of wrong length', _changed('gravity', [0.0, -9.81]),
     'gravity: must be a list of 3 numbers, got 2'),
    ('inertia not positive semi-definite', _changed('shoulder.inertia.ixy', 0.5),
     'shoulder.inertia: must be positive semi-definite'),
    ('negative moment', _changed('shoulder.inertia.ixx', -0.01),
     'shoulder.inertia: must be positive semi-definite'),
    ('massless link with inertia', _changed('shoulder.mass', 0.0),
     'shoulder.inertia: must be zero for a massless link'),
    ('zero effort limit', _changed('shoulder.effort_limit', 0.0),
     'shoulder.effort_limit: must be > 0, got 0.0'),
    ('negative collision threshold', _changed('shoulder.collision_threshold', -2.0),
     'shoulder.collision_threshold: must be >= 0, got -2.0'),
    ('collision threshold not a number', _changed('slide.collision_threshold', 'high'),
     "slide.collision_threshold: must be a number, got 'high'"),
    ('data for an unlisted joint', _changed('elbow', {'type': 'revolute'}),
     'elbow.type: unknown parameter (not a joint listed in joints'),
    # Finite values whose dynamics would overflow float64 (the documented 1e9 bound).
    ('huge origin', _changed('slide.origin_xyz', [1e308, 0.0, 0.0]),
     'slide.origin_xyz: must be at most 1e9 in magnitude (SI units; larger values overflow'),
    ('huge centre of mass', _changed('shoulder.com', [0.0, -1e10, 0.0]),
     'shoulder.com: must be at most 1e9 in magnitude'),
    ('huge mass', _changed('shoulder.mass', 1e308), 'shoulder.mass: must be at most 1e9'),
    ('huge inertia', _changed('shoulder.inertia.izz', 2e9), 'shoulder.inertia.izz: must be at'),
    ('huge gravity', _changed('gravity', [0.0, 0.0, -1e300]), 'gravity: must be at most 1e9'),
    ('planar_inertias not a bool', _changed('planar_inertias', 'yes'),
     "planar_inertias: must be true or false, got 'yes'"),
]


@pytest.mark.parametrize('tree, message', [case[1:] for case in MALFORMED],
                         ids=[case[0] for case in MALFORMED])
def test_malformed_config_is_rejected_with_its_message(tree, message):
    # as a robot file gives them to the node and the tools
    with pytest.raises(ConfigError) as raised:
        model_from_node_parameters(flatten_parameters(tree), 'bad.yaml')
    text = str(raised.value)
    assert message in text
    assert text.startswith('bad.yaml: ')


def test_valid_config_loads_with_defaults_filled_in():
    model = model_from_parameters(flatten_parameters(VALID), 'ok.yaml')
    assert model.joint_names == ('shoulder', 'slide')
    slide = model.joints[1]
    assert slide.is_prismatic
    np.testing.assert_array_equal(slide.origin_xyz, [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(slide.inertia, np.zeros((3, 3)))
    assert slide.effort_limit == float('inf')
    np.testing.assert_array_equal(model.effort_limits, [50.0, float('inf')])


def test_integers_are_accepted_where_floats_are_expected():
    tree = copy.deepcopy(VALID)
    tree['shoulder'].update({'mass': 2, 'axis': [0, 0, 1], 'origin_xyz': [0, 0, 1],
                             'inertia': {'ixx': 1, 'iyy': 1, 'izz': 1}})
    tree['gravity'] = [0, 0, -10]
    model = model_from_parameters(flatten_parameters(tree), 'ints.yaml')
    assert model.joints[0].mass == 2.0
    assert model.gravity.dtype == np.float64


def test_a_robot_file_may_not_mix_integers_and_floats_in_an_array(tmp_path):
    # rcl refuses such an array in a parameter file, so the tools refuse it too.
    tree = _changed('shoulder.origin_xyz', [0.0, 0, 1])
    path = _write(tmp_path, yaml.safe_dump({'/**': {'ros__parameters': tree}}))
    with pytest.raises(ConfigError, match=r'shoulder\.origin_xyz: mixes integers and floats, '
                                          'which a ROS 2 parameter cannot hold'):
        load_model(path)
    # The Python API takes any numbers.
    assert model_from_parameters(tree).joints[0].origin_xyz.tolist() == [0.0, 0.0, 1.0]


def test_axis_is_normalised():
    model = model_from_parameters(flatten_parameters(_changed('shoulder.axis', [0.0, 3.0, 4.0])))
    np.testing.assert_allclose(model.joints[0].axis, [0.0, 0.6, 0.8])


def test_model_arrays_are_immutable():
    model = load_model(CONFIG / 'seed_robot.yaml')
    with pytest.raises(ValueError):
        model.joints[0].com[0] = 1.0
    with pytest.raises(ValueError):
        model.joints[1].inertia[2, 2] = 1.0
    with pytest.raises(AttributeError):
        model.gravity = np.zeros(3)


def test_node_options_and_ros_parameters_are_not_model_keys():
    parameters = flatten_parameters(VALID)
    parameters.update({'acceleration_source': 'zero', 'use_sim_time': False,
                       'qos_overrides./joint_states.subscription.depth': 5})
    assert model_from_node_parameters(parameters).dof == 2
    # The model alone knows no node options: to it they are unknown keys.
    with pytest.raises(ConfigError, match='acceleration_source: unknown parameter'):
        model_from_parameters(parameters)


def test_triangle_inequality_violation_is_a_warning_unless_declared_planar(tmp_path):
    from inverse_dynamics.mathematics.model import model_notes

    # The shipped robot declares its Izz-only inertias: a note, no warning.
    seed = load_model(CONFIG / 'seed_robot.yaml')
    assert seed.planar_inertias and model_warnings(seed) == []
    assert model_notes(seed) == [
        f'{CONFIG / "seed_robot.yaml"}: planar_inertias: every revolute axis is parallel to '
        '[0.0, 0.0, 1.0] (base axes), so only the inertia about it acts; the inertias of joint1, '
        'joint2, joint3, joint4, joint5, joint6 are not those of rigid bodies, as declared']
    # A user's file with the same inertias and no declaration is warned about.
    text = (CONFIG / 'seed_robot.yaml').read_text()
    copy = _write(tmp_path, text.replace('planar_inertias: true', ''), 'my_robot.yaml')
    mine = load_model(copy)
    assert not mine.planar_inertias and model_notes(mine) == []
    assert model_warnings(mine) == [
        f'{copy}: inertia of joint1, joint2, joint3, joint4, joint5, joint6: principal moments '
        'violate the triangle inequality, so no rigid body has them (exact only for rotation '
        'about one principal axis; a robot whose revolute axes are all parallel can declare '
        'planar_inertias: true)']
    np.testing.assert_array_equal(inverse_dynamics(mine, *np.ones((3, 6))),
                                  inverse_dynamics(seed, *np.ones((3, 6))))
    # Rigid bodies need no declaration, and get neither.
    valid = model_from_parameters(flatten_parameters(VALID))
    assert model_warnings(valid) == [] and model_notes(valid) == []
    assert model_notes(model_from_parameters(_planar())) == []


@pytest.mark.parametrize('slide, axis', [
    ({'type': 'revolute'}, [1.0, 0.0, 0.0]),
    ({'type': 'revolute', 'axis': [0.0, 0.0, 1.0], 'origin_rpy': [1.5707963267948966, 0, 0]},
     [0.0, -1.0, 0.0]),
], ids=['crossed axes', 'a turned frame'])
def test_a_planar_declaration_that_the_axes_contradict_is_a_warning(slide, axis):
    from inverse_dynamics.mathematics.model import model_notes

    tree = _planar(slide=slide)
    tree['slide']['inertia'] = {'izz': 0.01}
    model = model_from_parameters(flatten_parameters(tree), 'mine.yaml')
    assert model_warnings(model) == [
        f'mine.yaml: planar_inertias: true, but the axis of slide {axis} is not parallel to '
        'that of shoulder [0.0, 0.0, 1.0] (base axes, q = 0): the links do not all turn about '
        'one direction, so the declaration does not hold',
        'mine.yaml: inertia of slide: principal moments violate the triangle inequality, so no '
        'rigid body has them (exact only for rotation about one principal axis; a robot whose '
        'revolute axes are all parallel can declare planar_inertias: true)']
    assert model_notes(model) == []


def _write(tmp_path, text, name='robot.yaml'):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize('text, message', [
    ('inverse_dynamics: [1, 2', 'not valid YAML'),
    ('- 1\n- 2\n', 'must be a ROS 2 parameter file'),
    ('other_node:\n  ros__parameters:\n    joints: [a]\n', 'no parameters for node'),
    ('inverse_dynamics:\n  joints: [a]\n', 'must hold exactly one key, ros__parameters'),
    ('inverse_dynamics:\n  ros__parameters: 3\n', 'ros__parameters: must be a map'),
])
def test_malformed_file_is_rejected_with_its_message(tmp_path, text, message):
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError, match=message) as raised:
        load_model(path)
    assert str(raised.value).startswith(str(path))


def test_missing_file_names_the_file(tmp_path):
    with pytest.raises(ConfigError, match='missing.yaml: cannot read'):
        load_model(tmp_path / 'missing.yaml')


def test_wildcard_and_namespaced_entries_apply_in_file_order(tmp_path):
    tree = copy.deepcopy(VALID)
    document = {
        '/**': {'ros__parameters': tree},
        '/arm/inverse_dynamics': {'ros__parameters': {'slide': {'mass': 4.0}}},
        'robot_state_publisher': {'ros__parameters': {'robot_description': '<robot/>'}},
    }
    path = _write(tmp_path, yaml.safe_dump(document))
    parameters = load_parameters_file(path)
    assert parameters['slide.mass'] == 4.0
    assert 'robot_description' not in parameters
    assert load_model(path).joints[1].mass == 4.0


def test_the_largest_accepted_values_give_finite_dynamics():
    tree = _changed('shoulder.mass', 1e9)
    tree['shoulder'].update({'com': [1e9, 1e9, 1e9], 'origin_xyz': [1e9, -1e9, 1e9],
                             'inertia': {'ixx': 1e9, 'iyy': 1e9, 'izz': 1e9}})
    tree['slide'].update({'mass': 1e9, 'origin_xyz': [-1e9, 1e9, 1e9], 'com': [1e9, 0.0, 1e9]})
    tree['gravity'] = [1e9, -1e9, 1e9]
    model = model_from_parameters(tree)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, qd, qdd = rng.uniform(-10, 10, (3, 2))
        assert np.all(np.isfinite(inverse_dynamics(model, q, qd, qdd)))


@pytest.mark.parametrize('name', ['seed_robot.yaml', 'seed_robot_rigid.yaml', 'planar_2r.yaml'])
def test_model_to_parameters_reads_back_directly(name):
    model = load_model(CONFIG / name)
    again = model_from_parameters(model_to_parameters(model), 'again')
    assert model_to_parameters(again) == model_to_parameters(model)


def test_collision_thresholds_default_to_zero_and_read_back():
    model = load_model(CONFIG / 'planar_2r.yaml')
    np.testing.assert_array_equal(model.collision_thresholds, [0.0, 0.0])
    assert 'collision_threshold' not in model_to_parameters(model)['elbow']
    tree = model_to_parameters(model)
    tree['elbow']['collision_threshold'] = 4.5
    again = model_from_parameters(tree, 'again')
    np.testing.assert_array_equal(again.collision_thresholds, [0.0, 4.5])
    assert model_to_parameters(again)['elbow']['collision_threshold'] == 4.5


@pytest.mark.parametrize('name', ['seed_robot.yaml', 'seed_robot_rigid.yaml', 'planar_2r.yaml'])
def test_model_to_parameters_round_trips(tmp_path, name):
    model = load_model(CONFIG / name)
    document = {'inverse_dynamics': {'ros__parameters': model_to_parameters(model)}}
    again = load_model(_write(tmp_path, yaml.safe_dump(document)))
    rng = np.random.default_rng(1)
    q, qd, qdd = rng.uniform(-1, 1, (3, model.dof))
    np.testing.assert_array_equal(inverse_dynamics(again, q, qd, qdd),
                                  inverse_dynamics(model, q, qd, qdd))
    assert again.joint_names == model.joint_names
