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

"""The installed console script as a separate process, driven over DDS; exit codes and errors."""

from pathlib import Path
import signal

from inverse_dynamics import inverse_dynamics, load_model
from inverse_dynamics.testing import Probe
from node_support import joint_state, START_TIMEOUT
import numpy as np
import pytest
from seed_case import C_QD_PLUS_G as SEED_C_QD_PLUS_G, CONFIG, Q, QD
import yaml

pytestmark = pytest.mark.dds


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM],
                         ids=['SIGINT', 'SIGTERM'])
def test_console_script_answers_and_stops_cleanly(ros, node_process, stop_signal):
    process = node_process('--params-file', str(CONFIG / 'seed_robot.yaml'))
    probe = Probe(ros, process.namespace)
    try:
        torques, commands = probe.connect(joint_state(), timeout=START_TIMEOUT)
    finally:
        probe.destroy()
    # Stamps repeat while connecting, so the acceleration is zero: tau = C qd + g.
    np.testing.assert_allclose(torques.effort, SEED_C_QD_PLUS_G, rtol=0, atol=1e-8)
    np.testing.assert_allclose(commands.data, SEED_C_QD_PLUS_G, rtol=0, atol=1e-8)
    process.process.send_signal(stop_signal)
    assert process.wait() == 0, process.output
    assert 'Traceback' not in process.output


def test_default_robot_without_parameter_file(ros, node_process):
    process = node_process('-p', 'acceleration_source:=zero')
    probe = Probe(ros, process.namespace)
    try:
        torques, _ = probe.connect(joint_state(), timeout=START_TIMEOUT)
    finally:
        probe.destroy()
    np.testing.assert_allclose(torques.effort, SEED_C_QD_PLUS_G, rtol=0, atol=1e-8)
    process.process.send_signal(signal.SIGINT)
    assert process.wait() == 0
    assert 'no --params-file and no joints parameter: using the default robot' in process.output
    assert 'seed_robot.yaml' in process.output
    # A newcomer's first run: the shipped robot's declared Izz-only inertias are a note.
    assert '[WARN]' not in process.output, process.output
    assert 'planar_inertias: every revolute axis is parallel to [0.0, 0.0, 1.0]' in process.output


def test_a_copy_of_the_robot_without_the_declaration_is_warned_about(ros, tmp_path, node_process):
    copy = tmp_path / 'my_robot.yaml'
    copy.write_text((CONFIG / 'seed_robot.yaml').read_text().replace('planar_inertias: true', ''))
    process = node_process('--params-file', str(copy))
    probe = Probe(ros, process.namespace)
    try:
        probe.connect(joint_state(), timeout=START_TIMEOUT)
    finally:
        probe.destroy()
    process.process.send_signal(signal.SIGINT)
    assert process.wait() == 0
    warnings = [line for line in process.output.splitlines() if '[WARN]' in line]
    assert len(warnings) == 1 and warnings[0].endswith(
        f'{copy}: inertia of joint1, joint2, joint3, joint4, joint5, joint6: principal moments '
        'violate the triangle inequality, so no rigid body has them (exact only for rotation '
        'about one principal axis; a robot whose revolute axes are all parallel can declare '
        'planar_inertias: true)'), process.output


def _write_parameters(path: Path, key='/**', **changes) -> Path:
    document = yaml.safe_load((CONFIG / 'seed_robot.yaml').read_text())
    parameters = document.pop('/**')['ros__parameters']
    for dotted, value in changes.items():
        joint, name = dotted.split('.')
        parameters[joint][name] = value
    path.write_text(yaml.safe_dump({key: {'ros__parameters': parameters}}))
    return path


def test_parameter_file_is_the_model(ros, tmp_path, node_process):
    changed = _write_parameters(tmp_path / 'heavier.yaml', **{'joint2.mass': 3.5})
    process = node_process('--params-file', str(changed), '-p', 'acceleration_source:=zero')
    probe = Probe(ros, process.namespace)
    try:
        torques, _ = probe.connect(joint_state(), timeout=START_TIMEOUT)
    finally:
        probe.destroy()
    expected = inverse_dynamics(load_model(changed), Q, QD, np.zeros(6))
    assert abs(expected[0] - SEED_C_QD_PLUS_G[0]) > 0.1
    np.testing.assert_allclose(torques.effort, expected, rtol=0, atol=1e-9)
    process.process.send_signal(signal.SIGINT)
    assert process.wait() == 0
    assert 'default robot' not in process.output


def test_parameter_file_for_another_node_name_is_an_error(tmp_path, node_process):
    # The plain node-name key does not apply to a namespaced node; the node says so instead of
    # quietly running the default robot, even when a -p override reaches the node.
    plain = _write_parameters(tmp_path / 'plain_key.yaml', key='inverse_dynamics')
    process = node_process('--params-file', str(plain), '-r', '__ns:=/elsewhere',
                           '-p', 'acceleration_source:=zero')
    assert process.wait() != 0
    stderr = process.stderr_path.read_text()
    assert 'no entry applies to node /elsewhere/inverse_dynamics' in stderr
    assert 'top-level keys: inverse_dynamics' in stderr
    assert '/**/inverse_dynamics' in stderr
    assert 'Traceback' not in process.output


def test_invalid_configuration_exits_with_one_error_line(tmp_path, node_process):
    bad = _write_parameters(tmp_path / 'bad_robot.yaml', **{'joint2.mass': -1.0})
    process = node_process('--params-file', str(bad))
    assert process.wait() != 0
    errors = [line for line in process.stderr_path.read_text().splitlines()
              if 'error' in line.lower()]
    assert len(errors) == 1, process.output
    # named as the tools name it: the file, then the parameter
    assert errors[0] == (f'inverse_dynamics_node: error: {bad}: joint2.mass: must be >= 0 (0 '
                         'for a massless link), got -1.0')
    assert 'Traceback' not in process.output


def test_unknown_mode_exits_with_its_name(node_process):
    process = node_process('--params-file', str(CONFIG / 'seed_robot.yaml'),
                           '-p', 'velocity_source:=guess')
    assert process.wait() != 0
    assert "velocity_source: must be one of message, differentiate, zero, got 'guess'" \
        in process.stderr_path.read_text()
    assert 'Traceback' not in process.output


def test_mixed_array_in_a_parameter_file_is_explained(tmp_path, node_process):
    bad = tmp_path / 'mixed.yaml'
    bad.write_text('inverse_dynamics:\n  ros__parameters:\n    gravity: [0, 0, -9.81]\n')
    process = node_process('--params-file', str(bad))
    assert process.wait() == 1
    assert process.stderr_path.read_text().strip() == (
        f'inverse_dynamics_node: error: {bad}: gravity: mixes integers and floats, which a ROS 2 '
        'parameter cannot hold; write every element as a float (e.g. 0.0), got [0, 0, -9.81]')
    assert 'Traceback' not in process.output


def test_missing_parameter_file_is_named_before_rcl_reads_it(tmp_path, node_process):
    missing = tmp_path / 'no_such_robot.yaml'
    process = node_process('--params-file', str(missing))
    assert process.wait() == 1
    assert process.stderr_path.read_text().strip() == (
        f'inverse_dynamics_node: error: {missing}: cannot read: No such file or directory')


def test_a_urdf_as_parameter_file_points_at_the_two_ways_to_use_it(tmp_path, node_process):
    urdf = tmp_path / 'arm.urdf'
    urdf.write_text('<?xml version="1.0"?>\n<robot name="arm"><link name="base"/></robot>\n')
    process = node_process('--params-file', str(urdf))
    assert process.wait() == 1
    assert process.stderr_path.read_text().strip() == (
        f'inverse_dynamics_node: error: {urdf}: is XML (a URDF?), not a ROS 2 parameter file: '
        'convert it with "urdf_to_params arm.urdf --output robot.yaml", or run the node with '
        '-p model_source:=robot_description and publish the URDF on robot_description')


def test_renamed_and_namespaced_node_reads_the_shipped_file(ros, node_process):
    process = node_process('--params-file', str(CONFIG / 'seed_robot.yaml'),
                           '-r', '__node:=left_id', '-r', '__ns:=/left_arm',
                           '-p', 'acceleration_source:=zero')
    probe = Probe(ros, process.namespace)
    try:
        torques, _ = probe.connect(joint_state(), timeout=START_TIMEOUT)
    finally:
        probe.destroy()
    np.testing.assert_allclose(torques.effort, SEED_C_QD_PLUS_G, rtol=0, atol=1e-8)
    process.process.send_signal(signal.SIGINT)
    assert process.wait() == 0, process.output
    assert f'model from {CONFIG / "seed_robot.yaml"}: 6 joints' in process.output


def test_the_keys_listed_for_a_renamed_node_are_its_own(tmp_path, node_process):
    plain = _write_parameters(tmp_path / 'plain_key.yaml', key='inverse_dynamics')
    process = node_process('--params-file', str(plain), '-r', '__node:=left_id')
    assert process.wait() != 0
    stderr = process.stderr_path.read_text()
    assert ('no entry applies to node /left_id (top-level keys: inverse_dynamics); write its '
            'parameters under one of: /**, /**/left_id, /left_id, left_id') in stderr


def test_a_parameter_file_without_a_robot_is_not_the_default_robot(tmp_path, node_process):
    options = tmp_path / 'options_only.yaml'
    options.write_text('/**:\n  ros__parameters:\n    acceleration_source: zero\n')
    process = node_process('--params-file', str(options))
    assert process.wait() != 0
    stderr = process.stderr_path.read_text()
    assert f'{options}: joints: missing (required' in stderr
    assert 'the default robot is used only when no --params-file is given' in stderr
    assert 'Traceback' not in process.output
