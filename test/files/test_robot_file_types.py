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
A wrong type anywhere in a robot file is a ConfigError of one line that names the key.

The table (test/wrong_types.py: every key the file accepts x the values of other types) goes
through :func:`load_model`, as the tools read a file; the tools' and the node's own runs are in
test/cli and test/node. Never another exception: pytest.raises(ConfigError) lets any other
one through as a failure.
"""

from inverse_dynamics import ConfigError, load_model
from inverse_dynamics.robot_files.params_file import read_parameters_file
import pytest
import wrong_types
from wrong_types import BASE, case_ids, expected_message, FILE_CASES, KEYS, robot_file
import yaml


def test_the_base_robot_is_valid_and_uses_every_key(tmp_path):
    path = tmp_path / 'robot.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': BASE}}))
    model = load_model(path)
    assert model.dof == 2 and model.payload is not None
    assert model.joints[0].armature and model.joints[0].coulomb_friction
    assert {key for key, _ in KEYS} >= {'joints', 'gravity', 'payload.joint', 'use_sim_time'}


@pytest.mark.parametrize('key, label, value', FILE_CASES, ids=case_ids(FILE_CASES))
def test_a_wrong_type_is_one_line_naming_the_key(tmp_path, key, label, value):
    path = robot_file(tmp_path / 'robot.yaml', key, value)
    with pytest.raises(ConfigError) as raised:
        load_model(path)
    assert expected_message(str(raised.value), str(path), key), str(raised.value)


@pytest.mark.parametrize('value, message', [
    # The node's own words for the issue's examples, now the tools' too.
    (6, 'joints: must be a list of joint names, got 6'),
    (True, 'joints: must be a list of joint names, got True'),
    (-1, 'joints: must be a list of joint names, got -1'),
    (wrong_types.NAN, 'joints: must be a list of joint names, got nan'),
    ([['shoulder'], ['elbow']], 'joints: must be a value or a list of numbers, strings or '
     'booleans (a ROS 2 parameter holds no nested lists, maps or nulls), got '
     "[['shoulder'], ['elbow']]"),
])
def test_the_issue_s_joints_values(tmp_path, value, message):
    path = robot_file(tmp_path / 'robot.yaml', 'joints', value)
    with pytest.raises(ConfigError) as raised:
        load_model(path)
    assert str(raised.value) == f'{path}: {message}'


@pytest.mark.parametrize('key, value, message', [
    ('shoulder.mass', {}, 'shoulder.mass: must be a value, got an empty map {} (rcl would '
     'misread the keys after it); give one or remove the key'),
    ('payload.com', None, 'payload.com: must be a value, got null (rcl would read the string '
     '"null"); give one or remove the key'),
    ('gravity', [], 'gravity: must be a list of values, got [] (rcl would read no value); give '
     'them or remove the key'),
    ('shoulder.axis', [1.0, 'a', 0.0], 'shoulder.axis: mixes floats and strings, which a ROS '
     "2 parameter cannot hold, got [1.0, 'a', 0.0]"),
    ('shoulder.inertia', 5, 'shoulder.inertia: must be a map of ixx, ixy, ixz, iyy, iyz, izz '
     '[kg m^2], got 5'),
    ('shoulder', 5, "shoulder: must be a map of the joint's parameters (type, axis, origin_xyz, "
     'origin_rpy, mass, com, inertia, effort_limit, armature, friction, '
     'collision_threshold), got 5'),
    ('gravity', {'x': 1.0}, 'gravity: must be a single value, not a map (got gravity.x)'),
    ('enabled', {'x': 1.0}, 'enabled: must be a single value, not a map (got enabled.x)'),
    ('use_sim_time', 6, 'use_sim_time: must be true or false, got 6'),
    ('qos_overrides./joint_states.subscription.depth', -5,
     'qos_overrides./joint_states.subscription.depth: must be an integer >= 0 (the queue '
     'depth), got -5'),
    ('velocity_source', 6, 'velocity_source: must be a string, got 6'),
    ('diagnostics_period', 'abc', "diagnostics_period: must be a number, got 'abc'"),
])
def test_messages_say_what_to_write(tmp_path, key, value, message):
    path = robot_file(tmp_path / 'robot.yaml', key, value)
    with pytest.raises(ConfigError) as raised:
        load_model(path)
    assert str(raised.value) == f'{path}: {message}'


def test_what_rcl_cannot_read_is_refused_for_every_node_of_the_file(tmp_path):
    # rcl parses the whole file for any node: another node's empty map fails it as well.
    path = tmp_path / 'two.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': BASE},
                                    'controller_manager': {'ros__parameters': {'gains': {}}}}))
    with pytest.raises(ConfigError, match=r': gains: must be a value, got an empty map'):
        read_parameters_file(path)
