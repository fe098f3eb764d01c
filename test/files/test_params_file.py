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
The ROS 2 parameter file: rcl's node-key matching, checks before rcl, the model's share.

The key matching is checked against rcl itself: a subprocess starts rclpy with the file and
nodes of several names and namespaces, and reports which parameters reach each.
"""

import json
import os
import subprocess
import sys

from inverse_dynamics import ConfigError, load_model, model_from_node_parameters
from inverse_dynamics.offline.outputs import write_text_file
from inverse_dynamics.robot_files.params_file import (
    format_parameter_file, key_matches_node, key_names_node, load_parameters_file, load_yaml,
    matching_keys, model_parameters, parameter_file_arguments, parameters_for_node, rcl_scalar,
    read_parameters_file)
import pytest
from support import CONFIG
import yaml

NODES = ['/inverse_dynamics', '/left_arm/inverse_dynamics', '/robot/left_arm/inverse_dynamics',
         '/left_id', '/left_arm/left_id']
KEYS = ['/**', 'inverse_dynamics', '/inverse_dynamics', '/**/inverse_dynamics',
        '/left_arm/inverse_dynamics', '/*/inverse_dynamics', '/left_arm/*', '/**/left_id',
        'left_arm/inverse_dynamics', '/robot/**', '/**/left_arm/*']
RCL_PROBE = """
import json, sys
import rclpy
from rclpy.context import Context
from rclpy.node import Node
context = Context()
rclpy.init(args=['--ros-args', '--params-file', sys.argv[1]], context=context)
reached = {}
for fqn in json.loads(sys.argv[2]):
    namespace, _, name = fqn.rpartition('/')
    node = Node(name, namespace=namespace or '/', context=context,
                automatically_declare_parameters_from_overrides=True)
    reached[fqn] = sorted(n for n in node._parameters if n.startswith('key_'))
    node.destroy_node()
rclpy.shutdown(context=context)
print(json.dumps(reached))
"""


def test_key_matching_agrees_with_rcl(tmp_path):
    # One parameter per key, named after its position, so rcl's answer says which keys apply.
    document = {key: {'ros__parameters': {f'key_{index}': index}}
                for index, key in enumerate(KEYS)}
    path = tmp_path / 'keys.yaml'
    path.write_text(yaml.safe_dump(document))
    environment = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                       ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID') or str(11 + os.getpid() % 9))
    result = subprocess.run([sys.executable, '-c', RCL_PROBE, str(path), json.dumps(NODES)],
                            capture_output=True, text=True, env=environment, timeout=120)
    assert result.returncode == 0, result.stderr
    rcl = json.loads(result.stdout)
    for fqn in NODES:
        ours = sorted(f'key_{index}' for index, key in enumerate(KEYS)
                      if key_matches_node(key, fqn))
        assert ours == rcl[fqn], fqn
        assert sorted(parameters_for_node(path, fqn)) == ours
    assert rcl['/left_arm/left_id']  # the probe can tell keys apart at all


# Plain scalars where PyYAML's YAML 1.1 typing and rcl's differ, and some where they agree.
SPELLINGS = ['1e-05', '1e5', '1.5e0', '-2E+3', '.5', '5.', '+5', '-0', '0', '010', '08', '0x1A',
             '0X1f', '99999999999999999999', '1_000', '1:30', '2001-12-14', 'y', 'Y', 'n', 'N',
             'yes', 'Off', 'TRUE', 'inf', '-Infinity', 'nan', '.inf', '-.INF', '+.Inf', '.NaN',
             '1e999', '-1e999', '1e-310', '0x1p3', '0x1.8P1', '0x', '12abc', 'abc', '0.0',
             '1.0e-05', '3.141592653589793', '"1e5"', "'yes'", '"010"']
RCL_TYPES = """
import json, math, sys
import rclpy
from rclpy.context import Context
from rclpy.node import Node
context = Context()
rclpy.init(args=['--ros-args', '--params-file', sys.argv[1]], context=context)
node = Node('reader', context=context, automatically_declare_parameters_from_overrides=True)
read = {}
for name, parameter in node._parameters.items():
    if name.startswith('v_'):
        value = parameter.value
        read[name] = [type(value).__name__, repr(value)]
node.destroy_node()
rclpy.shutdown(context=context)
print(json.dumps(read))
"""


def _rcl_reads(path):
    environment = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                       ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID') or str(11 + os.getpid() % 9))
    result = subprocess.run([sys.executable, '-c', RCL_TYPES, str(path)], capture_output=True,
                            text=True, env=environment, timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_plain_values_are_typed_as_rcl_types_them(tmp_path):
    lines = ['/**:', '  ros__parameters:']
    lines += [f'    v_{index}: {text}' for index, text in enumerate(SPELLINGS)]
    lines.append('    v_list: [1e-05, 2.5, 1e5]')
    path = tmp_path / 'spellings.yaml'
    path.write_text('\n'.join(lines) + '\n')
    rcl = _rcl_reads(path)
    ours = load_yaml(path.read_text())['/**']['ros__parameters']
    assert len(rcl) == len(SPELLINGS) + 1
    for name, (kind, text) in rcl.items():
        value = ours[name]
        assert [type(value).__name__, repr(value)] == [kind, text], \
            (name, SPELLINGS[int(name[2:])] if name[2:].isdigit() else name)
    # Where PyYAML alone would differ: strings there, numbers for rcl (and here).
    assert yaml.safe_load('a: 1e-05')['a'] == '1e-05' and ours['v_0'] == 1e-05
    assert yaml.safe_load('a: 1_000')['a'] == 1000 and ours['v_14'] == '1_000'


def test_keys_stay_strings_and_empty_values_stay_null():
    assert load_yaml('yes: 1\n010: 2\non: 3\n1e5: 4') == {'yes': 1, '010': 2, 'on': 3, '1e5': 4}
    assert load_yaml('a:\nb: ~\nc: null') == {'a': None, 'b': None, 'c': None}
    assert rcl_scalar('0x') == '0x' and rcl_scalar('-010') == -8


def test_a_robot_file_in_rcls_number_spellings_loads(tmp_path):
    # PyYAML alone reads 0e0 and -981e-2 as strings ("gravity: must be ... numbers"); rcl, and
    # so the node, as numbers.
    seed = (CONFIG / 'seed_robot.yaml').read_text()
    spelled = seed.replace('gravity: [0.0, -9.81, 0.0]', 'gravity: [0e0, -981e-2, 0e0]')
    assert spelled != seed
    path = tmp_path / 'spelled.yaml'
    path.write_text(spelled)
    assert yaml.safe_load(spelled)['/**']['ros__parameters']['gravity'][1] == '-981e-2'
    assert load_model(path).gravity.tolist() == [0.0, -9.81, 0.0]


@pytest.mark.parametrize('fqn', NODES)
def test_the_suggested_keys_match(fqn):
    assert all(key_matches_node(key, fqn) for key in matching_keys(fqn))


def test_the_tools_read_any_namespace_but_not_other_nodes():
    assert key_names_node('/left_arm/inverse_dynamics')
    assert key_names_node('/**') and key_names_node('/robot/*')
    assert not key_names_node('robot_state_publisher')


def test_namespace_maps_nest_as_rcl_reads_them(tmp_path):
    path = tmp_path / 'nested.yaml'
    path.write_text('left_arm:\n  inverse_dynamics:\n    ros__parameters:\n      a: 1.0\n')
    assert read_parameters_file(path) == {'left_arm/inverse_dynamics': {'a': 1.0}}
    assert parameters_for_node(path, '/left_arm/inverse_dynamics') == {'a': 1.0}
    assert parameters_for_node(path, '/inverse_dynamics') == {}


@pytest.mark.parametrize('text, message', [
    ('<?xml version="1.0"?>\n<robot name="r"/>\n',
     'is XML (a URDF?), not a ROS 2 parameter file: convert it with "urdf_to_params'),
    ('/**:\n  ros__parameters:\n    gravity: [0, 0.0, -9.81]\n',
     'gravity: mixes integers and floats, which a ROS 2 parameter cannot hold'),
    ('/**: [1, 2', 'not valid YAML'),
    ('/**:\n  ros__parameters: {a: 1}\n  extra: 2\n',
     '/**: must hold exactly one key, ros__parameters, got ros__parameters, extra'),
    ('just text\n', 'must be a ROS 2 parameter file (a map of node names to ros__parameters)'),
])
def test_a_file_is_checked_before_rcl_reads_it(tmp_path, text, message):
    path = tmp_path / 'robot.yaml'
    path.write_text(text)
    with pytest.raises(ConfigError) as raised:
        read_parameters_file(path)
    assert str(raised.value).startswith(f'{path}: ')
    assert message in str(raised.value)
    assert '\n' not in str(raised.value)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match='absent.yaml: cannot read: No such file'):
        read_parameters_file(tmp_path / 'absent.yaml')


def test_node_options_and_ros_parameters_are_split_off():
    flat = load_parameters_file(CONFIG / 'seed_robot.yaml')
    flat.update({'velocity_source': 'zero', 'use_sim_time': True,
                 'qos_overrides./joint_states.subscription.depth': 1})
    model = model_parameters(flat)
    assert 'velocity_source' not in model and 'use_sim_time' not in model
    assert model_from_node_parameters(flat).dof == 6


def test_a_joint_may_not_be_named_like_a_node_option():
    with pytest.raises(ConfigError, match="joints: 'velocity_source' is a reserved"):
        model_parameters({'joints': ['velocity_source']}, 'x.yaml')


def test_params_file_arguments_are_found_among_the_ros_arguments():
    argv = ['prog', '--params-file', 'not_ros.yaml', '--ros-args', '--params-file', 'a.yaml',
            '-p', 'x:=1', '--params-file', 'b.yaml', '--', '--params-file', 'c.yaml']
    assert parameter_file_arguments(argv) == ('a.yaml', 'b.yaml')


def test_written_files_reach_any_node_name(tmp_path):
    path = tmp_path / 'out.yaml'
    write_text_file(path, format_parameter_file({'joints': ['a'], 'a': {
        'type': 'revolute', 'axis': [0.0, 0.0, 1.0], 'mass': 1.0}}))
    for fqn in NODES:
        assert parameters_for_node(path, fqn)['a.mass'] == 1.0
    assert load_model(path).joint_names == ('a',)


def test_a_failed_write_names_the_full_path_and_leaves_nothing(tmp_path):
    target = tmp_path / 'missing_directory' / 'robot.yaml'
    with pytest.raises(ConfigError) as raised:
        write_text_file(target, 'x: 1\n')
    assert str(raised.value) == (f'{target}: cannot write: the directory {target.parent} '
                                 'does not exist')
    assert list(tmp_path.iterdir()) == []
