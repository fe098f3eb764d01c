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

"""The compute_torques command line tool, end to end as a subprocess."""

import json
from pathlib import Path
import subprocess

import numpy as np
import pytest
import seed_case
from support import CONFIG, console_script

SEED = str(seed_case.SEED_FILE)
POSITION = '--position=' + ','.join(repr(value) for value in seed_case.Q.tolist())
VELOCITY = '--velocity=' + ','.join(repr(value) for value in seed_case.QD.tolist())
ACCELERATION = '--acceleration=' + ','.join(repr(value) for value in seed_case.QDD.tolist())


def run(*args):
    return subprocess.run([console_script('compute_torques'), *args], capture_output=True,
                          text=True, timeout=120)


def test_json_output_at_the_seed_state_gives_the_seed_numbers():
    result = run('--params-file', SEED, POSITION, VELOCITY, ACCELERATION, '--json')
    assert result.returncode == 0, result.stderr
    output = json.loads(result.stdout)
    assert set(output) == {'joint_names', 'M', 'C', 'g', 'friction', 'tau'}
    assert output['joint_names'] == [f'joint{index}' for index in range(1, 7)]
    assert np.shape(output['M']) == (6, 6)
    assert output['M'][0][0] == pytest.approx(seed_case.M11, abs=1e-9)
    assert output['C'][0][:2] == pytest.approx(seed_case.PRINTED_C[0, :2], abs=1e-9)
    assert output['g'][:2] == pytest.approx(seed_case.G12, abs=1e-9)
    assert output['tau'] == pytest.approx(seed_case.TAU, abs=1e-9)


def test_text_output_is_laid_out_like_the_seed_printout():
    result = run('--params-file', SEED, POSITION, VELOCITY, ACCELERATION)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == 'joints: joint1 joint2 joint3 joint4 joint5 joint6'
    assert lines[1] == 'M ='
    assert lines[2] == '[[ 1.2238  0.9716  0.0000  0.0235  0.0220  0.0020]'
    assert lines[8] == 'C ='
    assert lines[9] == '[[-0.0312 -0.0520  0.0000  0.0000  0.0000  0.0000]'
    assert lines[15] == 'g = [ 7.4528  3.5433  0.0000  0.0000  0.0000  0.0000]'
    assert lines[16] == 'f = [ 0.0000  0.0000  0.0000  0.0000  0.0000  0.0000]'
    assert lines[17] == 'tau = [ 7.7023  3.7665  0.4200  0.0091  0.0086  0.0010]'
    assert len(lines) == 18
    assert 'triangle inequality' in result.stderr


def test_precision_and_degrees():
    result = run('--params-file', SEED, '--position=50,30,0.15,90,-30,10', '--degrees',
                 '--velocity=0,0,0,0,0,0', '--precision', '6')
    assert result.returncode == 0, result.stderr
    assert 'g = [ 7.452819  3.543256  0.000000' in result.stdout


def test_velocity_and_acceleration_default_to_zero():
    result = run('--params-file', SEED, POSITION, '--json')
    output = json.loads(result.stdout)
    assert output['tau'] == pytest.approx(output['g'], abs=1e-12)
    assert np.count_nonzero(output['C']) == 0


def test_negative_values_in_equals_form():
    result = run('--params-file', str(CONFIG / 'planar_2r.yaml'), '--position=-0.5,-1e-1',
                 '--json')
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)['joint_names'] == ['shoulder', 'elbow']


@pytest.mark.parametrize('args, message', [
    (['--params-file', 'no/such/file.yaml', '--position=0'],
     'no/such/file.yaml: cannot read: No such file or directory'),
    (['--params-file', SEED, '--position=0,0,0'],
     '--position: expected 6 values (joints joint1, joint2, joint3, joint4, joint5, joint6), '
     "got 3: '0,0,0'"),
    (['--params-file', SEED, POSITION, '--velocity=0,0,0,0,0,x'],
     "--velocity: expected 6 comma-separated numbers, got '0,0,0,0,0,x'"),
    (['--params-file', SEED, POSITION, '--acceleration=0,0,0,0,0,nan'],
     "--acceleration: values must be finite, got '0,0,0,0,0,nan'"),
    (['--params-file', SEED, POSITION, '--precision', '-1'], '--precision: must be >= 0'),
])
def test_errors_print_one_line_and_exit_1(args, message):
    result = run(*args)
    assert result.returncode == 1
    assert result.stdout == ''
    assert result.stderr.strip() == f'compute_torques: error: {message}'
    assert 'Traceback' not in result.stderr


def test_bad_config_names_the_parameter(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(Path(SEED).read_text().replace('mass: 2.0', 'mass: -2.0'))
    result = run('--params-file', str(bad), '--position=0,0,0,0,0,0')
    assert result.returncode == 1
    assert result.stderr.strip() == (
        f'compute_torques: error: {bad}: joint2.mass: must be >= 0 (0 for a massless link), '
        'got -2.0')


def test_usage_errors_exit_non_zero_without_traceback():
    result = run('--position=0')
    assert result.returncode == 2
    assert 'the following arguments are required: --params-file' in result.stderr
    assert 'Traceback' not in result.stderr


def test_negative_values_after_a_space_are_read_as_values():
    spaced = run('--params-file', str(CONFIG / 'planar_2r.yaml'), '--position', '-0.5,-1e-1',
                 '--velocity', '-.2,0', '--json')
    joined = run('--params-file', str(CONFIG / 'planar_2r.yaml'), '--position=-0.5,-1e-1',
                 '--velocity=-.2,0', '--json')
    assert spaced.returncode == 0, spaced.stderr
    assert json.loads(spaced.stdout) == json.loads(joined.stdout)


def test_a_value_option_without_a_value_says_how_to_write_one():
    result = run('--params-file', SEED, '--position')
    assert result.returncode == 2
    assert result.stderr.splitlines()[-1] == (
        'compute_torques: error: argument --position: expected one argument (give a value '
        'list after it, and write negative values with "=": --position=-0.5,0.2)')


def test_friction_armature_and_payload_of_the_robot_file(tmp_path):
    import yaml
    from inverse_dynamics import inverse_dynamics, load_model, mass_matrix

    document = yaml.safe_load((CONFIG / 'planar_2r.yaml').read_text())
    parameters = document['/**']['ros__parameters']
    parameters['shoulder'].update({'armature': 0.3, 'friction': {'viscous': 0.5,
                                                                 'coulomb': 2.0}})
    parameters['payload'] = {'mass': 1.0, 'com': [0.3, 0.0, 0.0]}
    path = tmp_path / 'driven.yaml'
    path.write_text(yaml.safe_dump(document))
    result = run('--params-file', str(path), '--position=0.3,-0.2', '--velocity=1.5,-0.1',
                 '--acceleration=0.5,1.0', '--json')
    assert result.returncode == 0, result.stderr
    output = json.loads(result.stdout)
    # the closed form of the friction: viscous qd + coulomb tanh(qd / 0.01), elbow none
    assert output['friction'] == pytest.approx([0.5 * 1.5 + 2.0 * np.tanh(150.0), 0.0],
                                               abs=1e-12)
    model = load_model(path)
    q, qd, qdd = np.array([0.3, -0.2]), np.array([1.5, -0.1]), np.array([0.5, 1.0])
    assert output['tau'] == pytest.approx(inverse_dynamics(model, q, qd, qdd).tolist(),
                                          abs=1e-12)
    assert output['M'][0][0] == pytest.approx(mass_matrix(model, q)[0, 0], abs=1e-12)
    assert model.payload.mass == 1.0


def test_wrench_and_jacobian():
    from inverse_dynamics import inverse_dynamics, load_model
    from inverse_dynamics.dynamics import tip_jacobian

    model = load_model(seed_case.SEED_FILE)
    wrench = '--wrench=1.5,-2,0.5,0.1,0,-0.2'
    for frame in ('tip', 'base'):
        result = run('--params-file', SEED, POSITION, VELOCITY, ACCELERATION, wrench,
                     '--wrench-frame', frame, '--jacobian', '--json')
        assert result.returncode == 0, result.stderr
        output = json.loads(result.stdout)
        jacobian = tip_jacobian(model, seed_case.Q, frame)
        np.testing.assert_allclose(output['jacobian'], jacobian, rtol=0, atol=1e-15)
        w = np.array([1.5, -2, 0.5, 0.1, 0, -0.2])
        np.testing.assert_allclose(output['wrench_efforts'], jacobian.T @ w, rtol=0, atol=1e-12)
        np.testing.assert_allclose(output['tau'], inverse_dynamics(
            model, seed_case.Q, seed_case.QD, seed_case.QDD) + jacobian.T @ w, rtol=0,
            atol=1e-12)
    text = run('--params-file', SEED, POSITION, '--wrench', '-1,0,0,0,0,0', '--jacobian')
    assert text.returncode == 0, text.stderr
    lines = text.stdout.splitlines()
    assert lines[lines.index('J =') + 1].startswith('[[')
    assert any(line.startswith('J^T w = ') for line in lines)


def test_a_wrench_of_the_wrong_length_says_what_it_takes():
    result = run('--params-file', SEED, POSITION, '--wrench=1,2,3')
    assert result.returncode == 1
    assert result.stderr.strip() == ('compute_torques: error: --wrench: expected 6 values (fx, '
                                     "fy, fz [N], tx, ty, tz [N m]), got 3: '1,2,3'")
