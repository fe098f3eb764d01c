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

"""The identify_dynamics tool: excite, record (simulated), identify, use; and its errors."""

import json
import re
import subprocess
import sys

from inverse_dynamics import (
    inverse_dynamics_batch, load_model, model_from_parameters, model_to_parameters)
from inverse_dynamics.offline import physical_fit
from inverse_dynamics.offline.csv_files import write_csv
from inverse_dynamics.offline.recording import read_recording
from inverse_dynamics.tools.identify_dynamics import main, without_round_off
import numpy as np
import pytest
from support import CONFIG, console_script, ROOT
import yaml

PLANAR = str(CONFIG / 'planar_2r.yaml')
SIGMA = 0.05


def run(*args):
    return subprocess.run([console_script('identify_dynamics'), *args], capture_output=True,
                          text=True, timeout=300)


def simulated(excitation, path, true, sigma=SIGMA, seed=1, rates=False):
    """Write the efforts of ``true`` along an excitation file, with noise, as a recording."""
    recording = read_recording(excitation, true.joint_names)
    tau = inverse_dynamics_batch(true, recording.position, recording.velocity,
                                 recording.acceleration)
    tau = tau + np.random.default_rng(seed).normal(scale=sigma, size=tau.shape)
    kinds = [('position', recording.position)]
    if rates:
        kinds += [('velocity', recording.velocity), ('acceleration', recording.acceleration)]
    columns = {f'{kind}.{name}': values[:, index] for kind, values in kinds + [('effort', tau)]
               for index, name in enumerate(true.joint_names)}
    write_csv(path, recording.time, columns)


def true_planar():
    tree = model_to_parameters(load_model(PLANAR))
    tree['elbow']['mass'] = 1.8  # a payload of 0.3 kg at the elbow's centre of mass
    for name in ('shoulder', 'elbow'):
        tree[name]['armature'] = 0.05
        tree[name]['friction'] = {'viscous': 0.3, 'coulomb': 0.4}
    return model_from_parameters(tree, 'true robot')


@pytest.fixture(scope='module')
def planar_run(tmp_path_factory):
    directory = tmp_path_factory.mktemp('identify')
    excitation = directory / 'excitation.csv'
    excited = run('--params-file', PLANAR, '--excite', str(excitation), '--duration', '30',
                  '--rate', '50')
    assert excited.returncode == 0, excited.stderr
    measured = directory / 'measured.csv'
    simulated(excitation, measured, true_planar())
    output, plot = directory / 'identified.yaml', directory / 'identified.png'
    result = run('--params-file', PLANAR, str(measured), '--output', str(output), '--plot',
                 str(plot))
    assert result.returncode == 0, result.stderr
    return excited, result, output, plot, excitation


def test_the_excitation_file_is_a_recording_within_the_default_limits(planar_run):
    excited, _, _, _, excitation = planar_run
    recording = read_recording(excitation, ('shoulder', 'elbow'))
    assert recording.samples == 1501 and recording.time[-1] == pytest.approx(30.0)
    assert recording.velocity is not None and recording.acceleration is not None
    assert np.abs(recording.position).max() <= 0.9 + 1e-6
    assert np.abs(recording.velocity).max() <= 1.8 + 1e-6
    assert '  shoulder: [-1, 1] rad, 2 rad/s (default)' in excited.stdout.splitlines()
    assert 'condition number of the stacked regressor' in excited.stdout


def test_the_report_names_the_base_parameters_of_the_closed_form(planar_run):
    # planar_2r.yaml: l1 = 1 m, so ZZ1R = ZZ1 + Ia1 + l1^2 m2 and MX1R = MX1 + l1 m2 print
    # without coefficients (test/core checks them for l1 = 0.8).
    lines = planar_run[1].stdout.splitlines()
    start = lines.index('  identifiable only in these combinations (2):')
    assert lines[start + 1:start + 3] == [
        '    shoulder.mcx + elbow.m   [kg m]',
        '    shoulder.izz + elbow.m + shoulder.armature   [kg m^2]']
    alone = lines[lines.index('  identifiable on their own (9):') + 1:start]
    assert ' '.join(alone).split() == [
        'shoulder.mcy', '[kg', 'm],', 'elbow.mcx', '[kg', 'm],', 'elbow.mcy', '[kg', 'm],',
        'elbow.izz', '[kg', 'm^2],', 'shoulder.viscous', '[N', 'm', 's/rad],',
        'shoulder.coulomb', '[N', 'm],', 'elbow.armature', '[kg', 'm^2],', 'elbow.viscous',
        '[N', 'm', 's/rad],', 'elbow.coulomb', '[N', 'm]']
    none = lines.index('  not identifiable, no effect on these efforts (13):')
    assert [name.strip() for name in ','.join(lines[none + 1:none + 3]).split(',')
            if name.strip()] == [
        'shoulder.m', 'shoulder.mcz', 'shoulder.ixx', 'shoulder.ixy', 'shoulder.iyy',
        'shoulder.ixz', 'shoulder.iyz', 'elbow.mcz', 'elbow.ixx', 'elbow.ixy', 'elbow.iyy',
        'elbow.ixz', 'elbow.iyz']
    assert any(line.startswith('Base parameters (Gautier and Khalil 1990): rank 11 of 26, '
                               'condition number ') for line in lines)


def _table_row(stdout, label):
    (line,) = [line for line in stdout.splitlines() if line.startswith(f'  {label}  ')]
    return np.array([float(value) for value in line[len(label) + 2:].split()])


def test_the_identified_robot_predicts_the_held_out_efforts(planar_run):
    stdout = planar_run[1].stdout
    identified = _table_row(stdout, 'identified, validation')
    prior = _table_row(stdout, 'prior, validation')
    assert np.all(identified <= 1.1 * SIGMA)
    assert np.all(prior > 10 * SIGMA)
    assert 'validation data: the last 300 samples of' in stdout


def test_the_output_loads_and_compute_torques_accepts_it(planar_run):
    _, result, output, plot, _ = planar_run
    model = load_model(output)
    text = output.read_text()
    assert text.startswith('# Robot model identified by identify_dynamics from')
    assert 'RMS effort error [N m | N] per joint (shoulder, elbow)' in text
    true = true_planar()
    rng = np.random.default_rng(4)
    q, qd, qdd = rng.uniform(-0.9, 0.9, (3, 2))
    torques = subprocess.run(
        [console_script('compute_torques'), '--params-file', str(output),
         '--position=' + ','.join(map(repr, q.tolist())),
         '--velocity=' + ','.join(map(repr, qd.tolist())),
         '--acceleration=' + ','.join(map(repr, qdd.tolist())), '--json'],
        capture_output=True, text=True, timeout=120)
    assert torques.returncode == 0, torques.stderr
    tau = np.array(json.loads(torques.stdout)['tau'])
    np.testing.assert_allclose(tau, inverse_dynamics_batch(model, q[None], qd[None],
                                                           qdd[None])[0], rtol=1e-12)
    # inside the excited range the identified robot is the true one, to the noise
    np.testing.assert_allclose(tau, inverse_dynamics_batch(true, q[None], qd[None],
                                                           qdd[None])[0], atol=0.05)
    assert plot.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert f'wrote {output}' in result.stdout


def test_the_output_writes_what_no_effort_determines_as_zero(planar_run):
    # The planar arm's out-of-plane moments come out of the fit at its round-off (1e-54 and
    # the like); the file says 0.0, and keeps the small values that the data did fit.
    written = yaml.safe_load(planar_run[2].read_text())['/**']['ros__parameters']
    for joint in ('shoulder', 'elbow'):
        assert written[joint]['com'][2] == 0.0, written[joint]['com']
        assert (written[joint]['inertia']['ixz'], written[joint]['inertia']['iyz']) == (0.0, 0.0)
    assert min(abs(written[joint]['com'][1]) for joint in ('shoulder', 'elbow')) > 1e-9


def _joint(**values):
    joint = {'type': 'revolute', 'axis': [0.0, 0.0, 1.0], 'origin_xyz': [0.0, 0.0, 0.0],
             'origin_rpy': [0.0, 0.0, 0.0], 'mass': 1.0, 'com': [0.1, 0.0, 0.0],
             'inertia': {'ixx': 0.1, 'ixy': 0.0, 'ixz': 0.0, 'iyy': 0.1, 'iyz': 0.0,
                         'izz': 0.1}}
    joint.update(values)
    return joint


def test_round_off_is_zero_beside_the_largest_value_of_its_kind():
    parameters = {'joints': ['a', 'b'], 'gravity': [0.0, 0.0, -9.81], 'a': _joint(
        origin_xyz=[1e-60, 0.0, 0.0], mass=2.0, com=[0.5, -6.4e-05, 1.7e-54],
        inertia={'ixx': 0.1, 'ixy': -3e-56, 'ixz': 2e-5, 'iyy': 0.15, 'iyz': 0.0, 'izz': 0.2},
        armature=0.05, friction={'viscous': 0.3, 'coulomb': 4e-55, 'smoothing_velocity': 0.01}),
        'b': _joint(mass=1e-13, com=[-0.0, 0.4, 0.0],
                    inertia={'ixx': 5e-14, 'ixy': 0.0, 'ixz': 0.0, 'iyy': 0.1, 'iyz': 1e-40,
                             'izz': 0.1},
                    armature=1e-9, friction={'viscous': 1e-54, 'coulomb': 0.4})}
    before = json.dumps(parameters)
    cleaned = without_round_off(parameters, ('a', 'b'))
    assert json.dumps(parameters) == before  # a copy; the argument is unchanged
    assert cleaned['a']['origin_xyz'] == [1e-60, 0.0, 0.0]  # the kinematics stay
    assert cleaned['a']['com'] == [0.5, -6.4e-05, 0.0]
    assert cleaned['a']['inertia'] == {'ixx': 0.1, 'ixy': 0.0, 'ixz': 2e-5, 'iyy': 0.15,
                                       'iyz': 0.0, 'izz': 0.2}
    assert (cleaned['a']['armature'], cleaned['a']['friction']) == (
        0.05, {'viscous': 0.3, 'coulomb': 0.0, 'smoothing_velocity': 0.01})
    # masses and moments stay, however small; an armature of 1e-9 is no round-off beside 0.05
    assert (cleaned['b']['mass'], cleaned['b']['inertia']['ixx']) == (1e-13, 5e-14)
    assert cleaned['b']['com'] == [0.0, 0.4, 0.0] and cleaned['b']['inertia']['iyz'] == 0.0
    assert (cleaned['b']['armature'], cleaned['b']['friction']) == (
        1e-9, {'viscous': 0.0, 'coulomb': 0.4})


def test_limits_from_a_urdf(tmp_path):
    result = run('--params-file', PLANAR, '--excite', str(tmp_path / 'x.csv'), '--duration',
                 '5', '--rate', '20', '--urdf', str(CONFIG / 'planar_2r.urdf'))
    assert result.returncode == 0, result.stderr
    assert f'  elbow: [-3.14, 3.14] rad, 3 rad/s ({CONFIG / "planar_2r.urdf"})' in \
        result.stdout.splitlines()
    recording = read_recording(tmp_path / 'x.csv', ('shoulder', 'elbow'))
    assert np.abs(recording.velocity).max() <= 0.9 * 3 + 1e-6


def _write(path, columns, rows):
    path.write_text(','.join(columns) + '\n' + ''.join(
        ','.join(repr(float(value)) for value in row) + '\n' for row in rows))
    return str(path)


@pytest.fixture
def recordings(tmp_path):
    """Return a function making small recordings of the planar arm, valid or broken."""
    time = np.arange(200) / 50.0
    q = np.column_stack([0.5 * np.sin(time), 0.3 * np.cos(2 * time)])
    tau = inverse_dynamics_batch(load_model(PLANAR), q, np.zeros_like(q), np.zeros_like(q))

    def make(kind):
        header = ['time', 'position.shoulder', 'position.elbow', 'effort.shoulder',
                  'effort.elbow']
        rows = np.column_stack([time, q, tau])
        if kind == 'no effort':
            header, rows = header[:3], rows[:, :3]
        elif kind == 'few':
            rows = rows[:8]
        elif kind == 'short':
            rows = rows[:12]
        elif kind == 'still':
            rows[:, 1:3] = 0.2
        elif kind == 'missing joint':
            header, rows = [header[0], header[1], header[3]], rows[:, [0, 1, 3]]
        elif kind == 'nan':
            rows = rows.astype(object)
            rows[5, 4] = float('nan')
        return _write(tmp_path / f'{kind.replace(" ", "_")}.csv', header, rows)
    return make


@pytest.mark.parametrize('kind, options, message', [
    ('no effort', (), 'no_effort.csv: no efforts (a CSV needs effort.<joint> columns, a bag '
     'JointStates with effort): the identification fits them'),
    ('few', (), 'few.csv: 8 samples, too few to derive rates (the differentiator needs at '
     'least 9)'),
    ('short', (), 'short.csv: 10 samples to fit, too few to identify 26 parameters (at least '
     '26: two efforts per parameter)'),
    ('still', ('--identify', 'friction,armature'), 'the motion excites none of the parameters '
     'to identify (every regressor column of friction, armature is zero: did the robot '
     'move?)'),
    ('missing joint', (), 'missing_joint.csv: no position.elbow column (every model joint '
     'needs one)'),
    ('nan', (), 'nan.csv: line 7, column effort.elbow: must be finite, got nan'),
    ('valid', ('--identify', 'inertia,mass'), "--identify: unknown group 'mass'"),
    ('valid', ('--output', '/nonexistent-directory/out.yaml'),
     '--output: /nonexistent-directory/out.yaml: cannot write: the directory '
     '/nonexistent-directory does not exist'),
    ('valid', ('--validation', 'missing.csv'), 'missing.csv: no such file or directory'),
])
def test_bad_inputs_give_one_line_and_exit_1(recordings, capsys, kind, options, message):
    path = recordings(kind)
    code = main(['--params-file', PLANAR, path, *options])
    captured = capsys.readouterr()
    assert code == 1, captured.out
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('identify_dynamics: error: '), captured.err
    assert message in lines[0]
    assert 'Traceback' not in captured.err


@pytest.mark.parametrize('arguments, message', [
    (['--params-file', 'missing.yaml', 'x.csv'], 'missing.yaml'),
    (['--params-file', PLANAR, '--excite', 'x.csv', '--duration', '-1'],
     '--duration: must be > 0 [s], got -1.0'),
    (['--params-file', PLANAR, '--excite', 'x.csv', '--duration', '5', '--rate', '0'],
     '--rate: must be > 0 [Hz], got 0.0'),
    (['--params-file', PLANAR, '--excite', 'x.csv', '--duration', '5', '--limits', '-1:1'],
     '--limits: expected 2 entries LOWER:UPPER[:VELOCITY] (joints shoulder, elbow), got 1: '
     "'-1:1'"),
    (['--params-file', PLANAR, '--excite', 'x.csv', '--duration', '5', '--limits',
      '-1:1,1:-1'], '--limits: elbow: the position limits must be finite with lower < upper, '
     'got 1.0, -1.0'),
    (['--params-file', PLANAR, '--excite', 'x.csv', '--duration', '5', '--limits',
      '-1:1:0,-1:1'], '--limits: shoulder: the velocity limit must be finite and > 0, got 0.0'),
    (['--params-file', PLANAR, '--excite', 'x.csv', '--duration', '5', '--limits',
      '-1:1,a:1'], "--limits: elbow: expected LOWER:UPPER[:VELOCITY] numbers, got 'a:1'"),
    (['--params-file', PLANAR, '--excite', 'x.csv', '--duration', '5', '--limits', '-1:1,-1:1',
      '--urdf', 'x.urdf'], '--limits and --urdf: give one of them'),
    (['--params-file', PLANAR, '--excite', 'x.csv', '--duration', '5', '--urdf',
      'missing.urdf'], 'missing.urdf: cannot read: No such file or directory'),
])
def test_bad_options_give_one_line_and_exit_1(capsys, arguments, message):
    assert main(arguments) == 1
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('identify_dynamics: error: ')
    assert message in err, err


@pytest.mark.parametrize('arguments, message', [
    (['--params-file', PLANAR], 'give INPUT (a recording to identify from), or --excite'),
    (['--params-file', PLANAR, '--excite', 'x.csv'], '--excite needs --duration'),
    (['--params-file', PLANAR, 'in.csv', '--excite', 'x.csv', '--duration', '1'],
     '--excite writes a trajectory: give no INPUT with it'),
])
def test_usage_errors_exit_2(capsys, arguments, message):
    with pytest.raises(SystemExit) as raised:
        main(arguments)
    assert raised.value.code == 2
    assert message in capsys.readouterr().err


BLOCKED = """
import importlib.abc, sys
class Blocked(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] == {module!r}:
            raise ImportError(f'{{name}} is blocked')
sys.meta_path.insert(0, Blocked())
from inverse_dynamics.tools.identify_dynamics import main, without_round_off
sys.exit(main({arguments!r}))
"""


@pytest.mark.parametrize('module, message', [
    ('scipy', 'the identification needs scipy: pip install scipy (or run make in the '
     'inverse_dynamics repository)'),
    ('matplotlib', '--plot: plotting needs the Python package matplotlib: pip install '
     'matplotlib (or run make in the inverse_dynamics repository)'),
])
def test_a_missing_optional_library_says_what_to_install(planar_run, tmp_path, module,
                                                         message):
    measured = planar_run[4].parent / 'measured.csv'
    arguments = ['--params-file', PLANAR, str(measured), '--plot', str(tmp_path / 'p.png')]
    result = subprocess.run([sys.executable, '-c', BLOCKED.format(module=module,
                                                                  arguments=arguments)],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 1
    assert result.stderr.strip().splitlines()[-1] == f'identify_dynamics: error: {message}'
    assert 'Traceback' not in result.stderr


def test_the_walk_through_in_the_doc_runs_as_written():
    # doc/identification.md: sh blocks run in order in one shell (source lines carry over),
    # the python block runs from the repository root, and the text block after the identify
    # command is part of what it prints.
    document = (ROOT / 'doc' / 'identification.md').read_text()
    blocks = re.findall(r'^```([a-z]*)\n(.*?)^```\n', document, flags=re.S | re.M)
    state, outputs = '', []
    for language, text in blocks:
        if language == 'python':
            result = subprocess.run([sys.executable, '-c', text], cwd=ROOT, capture_output=True,
                                    text=True, timeout=300)
            assert result.returncode == 0, result.stderr
        elif language == 'sh':
            for command in text.replace('\\\n', ' ').splitlines():
                command = command.strip()
                if not command or command.startswith('#'):
                    continue
                if command.startswith(('source ', 'export ')):
                    state += command + '\n'
                    continue
                result = subprocess.run(['bash', '-e', '-c', state + command], cwd=ROOT,
                                        capture_output=True, text=True, timeout=300)
                assert result.returncode == 0, f'{command}:\n{result.stdout}{result.stderr}'
                outputs.append(result.stdout)
        elif language == 'text':
            assert text in outputs[-1], outputs[-1]
    assert len(outputs) == 3
    assert load_model('/tmp/identified.yaml').joint_names == ('shoulder', 'elbow')


def test_a_fit_that_stops_early_is_a_one_line_warning_and_a_result(recordings, capsys,
                                                                   monkeypatch, tmp_path):
    monkeypatch.setattr(physical_fit, 'NEWTON_STEPS', 2)
    output = tmp_path / 'out.yaml'
    assert main(['--params-file', PLANAR, recordings('valid'), '--output', str(output)]) == 0
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert lines[-1].startswith('identify_dynamics: warning: the physically consistent fit '
                                'stopped early: 2 Newton steps did not centre'), captured.err
    assert 'Traceback' not in captured.err
    assert load_model(output).joint_names == ('shoulder', 'elbow')
    header = ' '.join(line.lstrip('# ') for line in output.read_text().splitlines()
                      if line.startswith('#'))
    assert lines[-1][len('identify_dynamics: warning: '):] in ' '.join(header.split())
