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
torque_profile on recordings with efforts: external efforts, residuals and collisions.

The recording: the seed arm along the differentiation tests' sinusoid, its efforts the model's
inverse dynamics minus J^T F of a push on the last link from 1.0 s to 1.5 s (a CSV and a bag
of the same samples). References: the core observer on the same samples (r to 1e-12), the
model's efforts (the residual, whose exact value is -J^T F in the push and 0 elsewhere, to the
derived accelerations' error), and the collision rule applied by hand.
"""

from bags import joint_state, typestore as _typestore, write_bag
from inverse_dynamics import (
    inverse_dynamics, load_model, model_from_parameters, model_to_parameters, MomentumObserver,
    read_recording, wrench_efforts, write_csv)
from inverse_dynamics.offline.profiles import (
    DETECTION_COLOUR, EXTERNAL_LINE, PLOT_DPI, THRESHOLD_COLOUR)
from inverse_dynamics.robot_files.params_file import format_parameter_file
from inverse_dynamics.tools.torque_profile import main
import numpy as np
import pytest
import seed_case
from sinusoid import trajectory

PUSH = np.array([5.0, 3.0, -30.0, 0.5, 0.2, 0.1])  # [N, N m] on the last link, in its axes
MODEL = load_model(seed_case.SEED_FILE)
JOINTS = MODEL.joint_names
STEP = 0.002  # [s]
SAMPLES = 1500


def pushed_samples():
    """Return (time, q, qd, effort, J^T F) of the pushed seed arm."""
    time = STEP * np.arange(SAMPLES)
    q, qd, effort, push = (np.empty((SAMPLES, 6)) for _ in range(4))
    for row, t in enumerate(time):
        q[row], qd[row], qdd = trajectory(t)
        push[row] = wrench_efforts(MODEL, q[row], PUSH, 'tip') if 1.0 <= t < 1.5 else 0.0
        effort[row] = inverse_dynamics(MODEL, q[row], qd[row], qdd) - push[row]
    return time, q, qd, effort, push


def write_recording(path, with_effort=True):
    time, q, qd, effort, _ = pushed_samples()
    columns = {}
    for kind, values in (('position', q), ('velocity', qd)) + ((('effort', effort),)
                                                               if with_effort else ()):
        columns.update((f'{kind}.{joint}', values[:, index])
                       for index, joint in enumerate(JOINTS))
    write_csv(path, time, columns)
    return path


def profile(capsys, *arguments):
    code = main([str(argument) for argument in arguments])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def read_output(path):
    import csv

    with open(path) as stream:
        rows = list(csv.reader(line for line in stream if not line.startswith('#')))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    return {name: values[:, index] for index, name in enumerate(header)}


def core_observer(time, q, qd, effort, gain):
    observer = MomentumObserver(MODEL, gain)
    return np.array([observer.update(t, *row) for t, *row in zip(time, q, qd, effort)])


def test_external_efforts_and_residuals_are_the_core_observer_s_and_effort_minus_tau(
        tmp_path, capsys):
    motion = write_recording(tmp_path / 'push.csv')
    code, out, err = profile(capsys, '--params-file', seed_case.SEED_FILE, motion, '--output',
                             tmp_path / 'out.csv', '--observer-gain', 80)
    assert code == 0, err
    columns = read_output(tmp_path / 'out.csv')
    time, q, qd, effort, push = pushed_samples()
    expected = core_observer(time, q, qd, effort, 80.0)
    recording = read_recording(motion, JOINTS)
    for index, joint in enumerate(JOINTS):
        np.testing.assert_allclose(columns[f'external.{joint}'], expected[:, index], rtol=0,
                                   atol=1e-12)
        # residual = effort - tau(derived qdd): -J^T F, to the derived acceleration's error
        residual = columns[f'residual.{joint}']
        np.testing.assert_allclose(residual, recording.effort[:, index]
                                   - columns[f'effort.{joint}'], rtol=0, atol=1e-12)
        inside = slice(10, -10)  # the differentiator's ends are one-sided
        np.testing.assert_allclose(residual[inside], -push[inside, index], rtol=0,
                                   atol=0.05 * np.abs(push).max() + 1e-6)
    # In the push, after 10 time constants, r is J^T F to its lag: 1 / K times its rate.
    late = (time >= 1.0 + 10 / 80.0) & (time < 1.5)
    rate = np.abs(np.diff(push[late], axis=0)).max(axis=0) / STEP
    np.testing.assert_allclose(expected[late], push[late], rtol=0, atol=1.2 * rate.max() / 80.0)
    assert np.abs(expected[late] - push[late]).max() > 0.1 * rate.max() / 80.0
    assert 'external efforts r (momentum observer, K = 80 1/s)' in out
    assert 'collisions' not in out  # no thresholds, none listed


def test_collision_thresholds_list_the_detections_as_the_node_finds_them(tmp_path, capsys):
    motion = write_recording(tmp_path / 'push.csv')
    time, q, qd, effort, push = pushed_samples()
    r = core_observer(time, q, qd, effort, 50.0)
    thresholds = 0.3 * np.abs(push).max(axis=0)
    thresholds[3] = 0.0  # never triggers
    # The rule by hand: from the first sample over until all were within for the hold (0.1 s).
    found, active, within_since = [], False, None
    for t, row in zip(time, r):
        over = (thresholds > 0) & (np.abs(row) > thresholds)
        if over.any():
            within_since = None
            if not active:
                active = True
                joint = int(np.argmax(np.where(over, np.abs(row) / np.where(
                    thresholds > 0, thresholds, 1.0), 0.0)))
                found.append((t, JOINTS[joint], row[joint]))
        elif active:
            within_since = t if within_since is None else within_since
            active = t - within_since < 0.1 - 1e-9
    assert len(found) == 1
    text = ','.join(repr(float(value)) for value in thresholds)
    code, out, err = profile(capsys, '--params-file', seed_case.SEED_FILE, motion,
                             f'--collision-threshold={text}', '--plot', tmp_path / 'out.png')
    assert code == 0, err
    lines = out.splitlines()
    header = lines.index(next(line for line in lines if line.startswith('collisions')))
    assert lines[header] == ('collisions (|r| beyond a threshold; over when all were within '
                             'for 0.1 s): 1')
    t, joint, value = found[0]
    assert lines[header + 1].startswith(f'  {joint} at {value:.4g} (threshold '
                                        f'{thresholds[JOINTS.index(joint)]:g}) at t = {t:.6f} s')
    assert ', over at t = ' in lines[header + 1]
    # One threshold for all joints, a longer hold.
    code, out, _ = profile(capsys, '--params-file', seed_case.SEED_FILE, motion,
                           '--collision-threshold', '1e9', '--collision-hold', '0.5')
    assert code == 0
    assert 'over when all were within for 0.5 s): 0' in out
    # The plot shows r, the thresholds and the detection.
    import matplotlib.image

    image = matplotlib.image.imread(tmp_path / 'out.png')
    assert image.shape[1] == 10 * PLOT_DPI
    for colour in (EXTERNAL_LINE[2], THRESHOLD_COLOUR, DETECTION_COLOUR):
        rgb = np.array([int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
        assert int((np.abs(image[:, :, :3] - rgb).max(axis=2) < 0.02).sum()) > 100, colour


def test_the_robot_file_s_collision_thresholds_are_used_by_default(tmp_path, capsys):
    tree = model_to_parameters(MODEL)
    for joint in JOINTS:
        tree[joint]['collision_threshold'] = 2.0
    robot = tmp_path / 'robot.yaml'
    robot.write_text(format_parameter_file(tree, ['the seed arm with thresholds']))
    assert model_from_parameters(tree).collision_thresholds.tolist() == [2.0] * 6
    motion = write_recording(tmp_path / 'push.csv')
    code, out, err = profile(capsys, '--params-file', robot, motion)
    assert code == 0, err
    assert 'within for 0.1 s): 1' in out


def test_a_bag_with_efforts_gives_the_same_external_efforts(tmp_path, capsys):
    time, q, qd, effort, _ = pushed_samples()
    typestore = _typestore()
    stamp0 = 1_700_000_000_000_000_000
    messages = [(stamp0 + int(round(t * 1e9)), joint_state(
        typestore, stamp0 + int(round(t * 1e9)), JOINTS, q[row], qd[row], effort[row]))
        for row, t in enumerate(time)]
    bag = tmp_path / 'push_bag'
    write_bag(bag, 'mcap', {'/joint_states': ('sensor_msgs/msg/JointState', messages)})
    code, _, err = profile(capsys, '--params-file', seed_case.SEED_FILE, bag, '--output',
                           tmp_path / 'bag.csv')
    assert code == 0, err
    columns = read_output(tmp_path / 'bag.csv')
    expected = core_observer(time, q, qd, effort, 50.0)
    for index, joint in enumerate(JOINTS):
        np.testing.assert_allclose(columns[f'external.{joint}'], expected[:, index], rtol=0,
                                   atol=1e-9)


@pytest.mark.parametrize('arguments, message', [
    (['--observer-gain', '0'], r'--observer-gain: must be finite and > 0 \[1/s\], got 0.0'),
    (['--observer-gain', 'nan'], r'--observer-gain: must be finite and > 0 \[1/s\], got nan'),
    (['--collision-threshold', '1,2'], r'--collision-threshold: expected 1 or 6 values \(joints '
                                       r'joint1, .*\), got 2: \'1,2\''),
    (['--collision-threshold', '-1'], r'--collision-threshold: must be >= 0.0, got -1.0'),
    (['--collision-threshold', 'high'], r'--collision-threshold: expected a number or 6 '
                                        r"comma-separated numbers \[N m \| N\], got 'high'"),
    (['--collision-threshold', 'inf'], r'--collision-threshold: must be finite, got inf'),
    (['--collision-hold', '-0.5'], r'--collision-hold: must be >= 0.0, got -0.5'),
])
def test_bad_observer_options_give_one_line(tmp_path, capsys, arguments, message):
    import re

    motion = write_recording(tmp_path / 'push.csv')
    code, out, err = profile(capsys, '--params-file', seed_case.SEED_FILE, motion, *arguments)
    assert (code, out) == (1, '')
    assert re.fullmatch(f'torque_profile: error: {message}\n', err.splitlines(True)[-1]), err


def test_observer_options_without_efforts_say_so(tmp_path, capsys):
    motion = write_recording(tmp_path / 'plan.csv', with_effort=False)
    code, out, err = profile(capsys, '--params-file', seed_case.SEED_FILE, motion,
                             '--collision-threshold', '3')
    assert (code, out) == (1, '')
    assert err.splitlines()[-1] == (
        f'torque_profile: error: --collision-threshold: {motion} has no efforts (a CSV needs '
        'effort.<joint> columns, a bag JointStates with effort), so there are no external '
        'efforts to estimate')
    # Without efforts and without those options: the profile as before, nothing external.
    code, out, _ = profile(capsys, '--params-file', seed_case.SEED_FILE, motion)
    assert code == 0 and 'external' not in out
