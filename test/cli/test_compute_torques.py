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

import importlib.metadata
import json
from pathlib import Path
import subprocess
import sys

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
    assert 'warning' not in result.stderr  # the shipped robot declares planar_inertias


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
    from inverse_dynamics import inverse_dynamics, load_model, mass_matrix
    import yaml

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
    from inverse_dynamics.mathematics.dynamics import tip_jacobian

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


UR5 = str(Path(importlib.metadata.distribution('example-robot-data').locate_file(
    'cmeel.prefix/share/example-robot-data/robots')) / 'ur_description/urdf/ur5_robot.urdf')


def test_the_jacobian_of_a_urdf_link_at_an_offset_from_its_joint():
    import pinocchio as pin

    q = [0.3, -1.1, 1.4, -0.2, 0.9, 0.4]
    reference = pin.buildModelFromUrdf(UR5)
    data = reference.createData()
    pin.computeJointJacobians(reference, data, np.array(q))
    pin.updateFramePlacements(reference, data)
    for axes, kind in (('tip', pin.ReferenceFrame.LOCAL),
                       ('base', pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)):
        result = run('--params-file', UR5, '--position=' + ','.join(map(str, q)), '--jacobian',
                     '--frame', 'tool0', '--wrench-frame', axes, '--json')
        assert result.returncode == 0, result.stderr
        expected = pin.getFrameJacobian(reference, data, reference.getFrameId('tool0'), kind)
        np.testing.assert_allclose(json.loads(result.stdout)['jacobian'], expected, rtol=0,
                                   atol=1e-12)
    # A joint's frame without a URDF; the last joint's by default.
    from inverse_dynamics import frame_jacobian, load_model

    model = load_model(seed_case.SEED_FILE)
    for frame in ('joint3', ''):
        result = run('--params-file', SEED, POSITION, '--jacobian', '--frame', frame, '--json')
        assert result.returncode == 0, result.stderr
        np.testing.assert_allclose(json.loads(result.stdout)['jacobian'],
                                   frame_jacobian(model, seed_case.Q, frame, 'frame'), rtol=0,
                                   atol=1e-15)


@pytest.mark.parametrize('args, code, message', [
    (['--params-file', SEED, POSITION, '--jacobian', '--frame', 'tool0'], 1,
     "compute_torques: error: --frame: 'tool0' is not a frame of "),
    (['--params-file', SEED, POSITION, '--frame', 'joint2'], 2,
     'compute_torques: error: --frame: only with --jacobian'),
    (['--params-file', SEED, '--symbolic', '--frame', 'joint2'], 2,
     'compute_torques: error: --frame: not used with --symbolic'),
    (['--params-file', 'missing.urdf', POSITION], 1,
     'compute_torques: error: missing.urdf: cannot read the URDF: No such file or directory'),
])
def test_bad_frames_and_urdfs_say_what_is_wrong(args, code, message):
    result = run(*args)
    assert result.returncode == code
    assert result.stderr.splitlines()[-1].startswith(message)
    assert 'Traceback' not in result.stderr


def test_a_wrench_of_the_wrong_length_says_what_it_takes():
    result = run('--params-file', SEED, POSITION, '--wrench=1,2,3')
    assert result.returncode == 1
    assert result.stderr.strip() == ('compute_torques: error: --wrench: expected 6 values (fx, '
                                     "fy, fz [N], tx, ty, tz [N m]), got 3: '1,2,3'")


# --- The closed form: --symbolic, --jacobians ------------------------------------------------

def _symbolic_json(*args):
    result = run(*args, '--symbolic', '--json')
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def _evaluate(output, q, qd):
    """Return M, C, g of the JSON's expressions (parsed back with its symbols) at (q, qd)."""
    import sympy as sp

    names = output['symbols']
    symbols = {name: sp.Symbol(name, real=True)
               for name in names['q'] + names['qd'] + list(names['parameters'])}
    values = {symbols[name]: value for name, value in zip(names['q'] + names['qd'],
                                                          [*q, *qd])}
    values.update((symbols[name], entry['value'])
                  for name, entry in names['parameters'].items())

    def number(text):
        return float(sp.sympify(text, locals=symbols).xreplace(values))
    return (np.array([[number(entry) for entry in row] for row in output['M']]),
            np.array([[number(entry) for entry in row] for row in output['C']]),
            np.array([number(entry) for entry in output['g']]))


@pytest.mark.parametrize('robot', ['seed_robot.yaml', 'seed_robot_rigid.yaml', 'planar_2r.yaml'])
@pytest.mark.parametrize('parameters', [False, True], ids=['numbers', 'symbols'])
def test_symbolic_json_evaluates_to_the_numeric_dynamics(robot, parameters):
    from inverse_dynamics import gravity_vector, load_model, mass_and_coriolis

    model = load_model(CONFIG / robot)
    output = _symbolic_json('--params-file', str(CONFIG / robot),
                            *(['--symbolic-parameters'] if parameters else []))
    assert set(output) == {'joint_names', 'M', 'C', 'g', 'symbols'}
    assert output['joint_names'] == list(model.joint_names)
    assert bool(output['symbols']['parameters']) == parameters
    rng = np.random.default_rng(3)
    for _ in range(2):
        q, qd = rng.uniform(-1.5, 1.5, model.dof), rng.uniform(-2, 2, model.dof)
        mass, coriolis, weight = _evaluate(output, q, qd)
        expected_mass, expected_coriolis = mass_and_coriolis(model, q, qd)
        for actual, expected in ((mass, expected_mass), (coriolis, expected_coriolis),
                                 (weight, gravity_vector(model, q))):
            np.testing.assert_allclose(actual, expected, rtol=0, atol=1e-12)


def test_symbolic_text_of_the_seed_robot_is_the_documents_form():
    result = run('--params-file', SEED, '--symbolic', '--symbolic-parameters')
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    # The document: C11 = -a1 dq2 sin(q2) (a2 m3 + a2 m4 + a2 m5 + a2 m6 + b2 m2), with
    # a1 = joint2.origin_xyz[0] (ox2), a2 = joint3.origin_xyz[0] (ox3), b2 = joint2.com[0] (cx2).
    moment = '(cx2*m2 + m3*ox3 + m4*ox3 + m5*ox3 + m6*ox3)'
    assert f'C11 = -ox2*qd2*{moment}*sin(q2)' in lines
    assert f'C12 = -ox2*(qd1 + qd2)*{moment}*sin(q2)' in lines
    assert f'C21 = ox2*qd1*{moment}*sin(q2)' in lines
    assert [line for line in lines if line.startswith('C')][1:] == [
        f'C11 = -ox2*qd2*{moment}*sin(q2)', f'C12 = -ox2*(qd1 + qd2)*{moment}*sin(q2)',
        f'C21 = ox2*qd1*{moment}*sin(q2)']  # after the heading: no other entry of C
    assert '  ox2 = 0.1 [m]: joint2.origin_xyz[0]' in lines
    assert '  cx2 = 0.2 [m]: joint2.com[0]' in lines
    assert 'deriving C (6 x 6) from the Christoffel symbols of M' in result.stderr


def test_symbolic_latex_is_an_align_block():
    result = run('--params-file', str(CONFIG / 'planar_2r.yaml'), '--symbolic', '--latex')
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith('% joints: q1 = shoulder, q2 = elbow')
    assert lines[1] == r'\begin{align*}' and lines[-1] == r'\end{align*}'
    assert r'C_{21} &= 0.6 \dot{q}_{1} \sin{\left(q_{2} \right)} \\' in lines


def test_jacobians_at_a_state_and_in_closed_form():
    from inverse_dynamics import load_model
    from inverse_dynamics.mathematics.kinematics import com_jacobians
    import sympy as sp

    model = load_model(seed_case.SEED_FILE)
    result = run('--params-file', SEED, POSITION, '--jacobians', '--json')
    assert result.returncode == 0, result.stderr
    links = json.loads(result.stdout)['links']
    linear, angular = com_jacobians(model, seed_case.Q)
    assert [link['joint'] for link in links] == list(model.joint_names)
    np.testing.assert_allclose([link['Jv'] for link in links], linear, rtol=0, atol=1e-15)
    np.testing.assert_allclose([link['Jw'] for link in links], angular, rtol=0, atol=1e-15)
    text = run('--params-file', SEED, POSITION, '--jacobians').stdout.splitlines()
    assert text[0] == 'joints: joint1 joint2 joint3 joint4 joint5 joint6'
    assert text.count('joints: joint1 joint2 joint3 joint4 joint5 joint6') == 1
    assert text[text.index('J3v =') + 1].startswith('[[')
    # The closed form, evaluated at the seed state, is the same.
    output = _symbolic_json('--params-file', SEED, '--jacobians')
    q = {sp.Symbol(f'q{index + 1}', real=True): value for index, value in
         enumerate(seed_case.Q)}
    for link, expected_linear, expected_angular in zip(output['links'], linear, angular):
        for key, expected in (('Jv', expected_linear), ('Jw', expected_angular)):
            actual = [[float(sp.sympify(entry, locals={str(s): s for s in q}).xreplace(q))
                       for entry in row] for row in link[key]]
            np.testing.assert_allclose(actual, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize('args, message', [
    (['--symbolic', POSITION], '--position: not used with --symbolic'),
    (['--symbolic', '--velocity=0,0,0,0,0,0'], '--velocity: not used with --symbolic'),
    (['--symbolic', '--jacobian'], '--jacobian: not used with --symbolic'),
    (['--symbolic', '--precision', '3'], '--precision: not used with --symbolic'),
    (['--symbolic', '--latex', '--json'], '--latex and --json: choose one'),
    ([POSITION, '--latex'], '--latex: only with --symbolic'),
    ([POSITION, '--symbolic-parameters'], '--symbolic-parameters: only with --symbolic'),
    ([], 'the following arguments are required: --position (or --symbolic)'),
])
def test_options_that_do_not_go_together_are_usage_errors(args, message):
    result = run('--params-file', SEED, *args)
    assert result.returncode == 2
    assert result.stderr.splitlines()[-1].startswith(f'compute_torques: error: {message}')
    assert 'Traceback' not in result.stderr


def test_symbolic_without_sympy_says_what_to_install():
    planar = str(CONFIG / 'planar_2r.yaml')
    code = ('import importlib.abc, sys\n'
            'class Blocked(importlib.abc.MetaPathFinder):\n'
            '    def find_spec(self, name, path=None, target=None):\n'
            "        if name.split('.')[0] == 'sympy':\n"
            "            raise ImportError('sympy is blocked')\n"
            'sys.meta_path.insert(0, Blocked())\n'
            'from inverse_dynamics.tools.compute_torques import main\n'
            f"sys.exit(main(['--params-file', {planar!r}, '--symbolic']))\n")
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 1
    assert result.stdout == ''
    (line,) = result.stderr.splitlines()
    assert line.startswith('compute_torques: error: the symbolic derivation needs sympy')
    assert 'pip install sympy' in line
    # Numbers at a state need no sympy.
    code = code.replace("'--symbolic']", "'--position=0.3,-0.2', '--json']")
    assert subprocess.run([sys.executable, '-c', code], capture_output=True,
                          timeout=120).returncode == 0
