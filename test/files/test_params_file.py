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
    format_parameter_file, key_matches_node, key_names_node, load_parameters_file, matching_keys,
    model_parameters, parameter_file_arguments, parameters_for_node, read_parameters_file)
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
