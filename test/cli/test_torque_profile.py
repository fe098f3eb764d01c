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
torque_profile end to end: efforts against the core, the summary against numpy, the outputs.

Inputs are made here: closed-form trajectories (sums of sines, so every derivative and its
bound is known) as CSV files, and bags written with rosbags itself, joints in changing orders
among other joints. Where the tool derives rates, its efforts are held to the bound that the
differentiator's error bound implies through tau's exact dependence on qd and qdd (below).
Most cases call main() in-process; subprocesses run the console script for exit codes, a
terminal, missing libraries and the walk-through in doc/motor_sizing.md.
"""

import math
import os
from pathlib import Path
import pty
import re
import shutil
import subprocess
import sys

from bags import JOINT_STATE, joint_state, typestore as _typestore, write_bag
from inverse_dynamics import (
    coriolis_matrix, gravity_vector, inverse_dynamics, load_model, mass_matrix)
from inverse_dynamics.mathematics.compilation import compile_kernels
from inverse_dynamics.mathematics.dynamics import friction_vector
from inverse_dynamics.offline.bags import ROSBAGS_HINT
from inverse_dynamics.offline.csv_files import write_csv
from inverse_dynamics.offline.outputs import MATPLOTLIB_HINT
from inverse_dynamics.offline.profiles import LIMIT_COLOUR, PLOT_DPI, PLOT_LINES, summarize, TERMS
from inverse_dynamics.offline.recording import (
    complete, derivative, derivative_error_bound, read_recording)
from inverse_dynamics.tools.torque_profile import main
import numpy as np
import pytest
import seed_case
from support import console_script, ROOT
import yaml

JOINTS = tuple(f'joint{number}' for number in range(1, 7))
T0_NS = 1_700_000_000_123_456_789
ROUNDING = 1e-8  # [rad/s, rad/s^2] round-off of the differentiator, with room (test_recording)

# q_j(t) = centre_j + sum_m amplitude_jm sin(omega_m t + phase_jm) [rad | m]
CENTRE = np.array([0.8, 0.5, 0.15, 1.5, -0.5, 0.2])
AMPLITUDE = np.array([[0.4, 0.1], [0.3, 0.15], [0.05, 0.02], [0.5, 0.2], [0.4, 0.1],
                      [0.6, 0.3]])
OMEGA = 2 * math.pi * np.array([0.6, 1.7])  # [rad/s]
PHASE = np.array([[0.0, 0.4], [0.5, 1.1], [1.0, 0.2], [1.5, 2.2], [2.0, 0.7], [2.5, 1.9]])


def sines(time, order=0):
    """Return the order-th time derivative of q at ``time``, shape (samples, 6)."""
    angle = OMEGA * np.asarray(time)[:, None, None] + PHASE + order * math.pi / 2
    value = (AMPLITUDE * OMEGA ** order * np.sin(angle)).sum(axis=2)
    return value + CENTRE if order == 0 else value


def derivative_bound(order):
    """Return M >= |d^order q / dt^order| everywhere, per joint."""
    return (AMPLITUDE * OMEGA ** order).sum(axis=1)


def jittered_time(samples, step=2e-3, seed=4):
    rng = np.random.default_rng(seed)
    return np.cumsum(step * (1 + rng.uniform(-0.3, 0.3, samples)))


def write_robot(path, limits=(None,) * 6, gravity=(1.5, -9.0, -3.0)):
    """
    Write the rigid seed robot with drives: armature, friction and effort limits [N m | N].

    Gravity is tilted so that every joint carries weight, and the links get ixx = iyy = izz / 2
    (real bodies: no warning; about the z axes they turn on, they change nothing).
    """
    document = yaml.safe_load(seed_case.RIGID_FILE.read_text())
    arm = document['/**']['ros__parameters']
    arm['gravity'] = list(gravity)
    for place, joint in enumerate(JOINTS):
        entry = arm[joint]
        izz = entry['inertia']['izz']
        entry['inertia'].update(ixx=izz / 2, iyy=izz / 2)
        entry.update(armature=0.01 * (place + 1),
                     friction={'viscous': 0.1 + 0.05 * place, 'coulomb': 0.3,
                               'smoothing_velocity': 0.05})
        if limits[place] is not None:
            entry['effort_limit'] = float(limits[place])
    Path(path).write_text(yaml.safe_dump(document))
    return str(path)


@pytest.fixture(scope='module')
def robot(tmp_path_factory):
    return write_robot(tmp_path_factory.mktemp('robot') / 'driven.yaml')


@pytest.fixture(scope='module', autouse=True)
def compiled(tmp_path_factory):
    """Run the tool once, and compile the bag reader, so that every kernel is in the cache."""
    directory = tmp_path_factory.mktemp('compiled')
    robot = write_robot(directory / 'robot.yaml')
    motion = write_motion(directory / 'plan.csv', np.arange(20) * 0.01, kinds=('position',))
    assert main(['--params-file', robot, motion, '--output', str(directory / 'out.csv')]) == 0
    compile_kernels(['bag reader'])


def write_motion(path, time, kinds=('position', 'velocity', 'acceleration')):
    columns = {}
    for order, kind in enumerate(('position', 'velocity', 'acceleration')):
        if kind in kinds:
            values = sines(time, order)
            columns.update((f'{kind}.{joint}', values[:, place])
                           for place, joint in enumerate(JOINTS))
    write_csv(path, time, {'unused': np.zeros(len(time)), **columns})
    return str(path)


def read_output(path):
    """Return (comment lines, {column: values}) of a CSV that torque_profile wrote."""
    lines = Path(path).read_text().splitlines()
    comments = [line[2:] for line in lines if line.startswith('# ')]
    names = lines[len(comments)].split(',')
    table = np.loadtxt(lines[len(comments) + 1:], delimiter=',', ndmin=2)
    return comments, {name: table[:, place] for place, name in enumerate(names)}


def joint_columns(columns, kind):
    return np.column_stack([columns[f'{kind}.{joint}'] for joint in JOINTS])


def profile(capsys, *args):
    """Run main() in-process; return (exit code, stdout, stderr)."""
    code = main([str(arg) for arg in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def run_script(*args, **kwargs):
    return subprocess.run([console_script('torque_profile'), *map(str, args)],
                          capture_output=True, text=True, timeout=120, **kwargs)


def core_efforts(model, q, qd, qdd):
    return np.array([inverse_dynamics(model, *state) for state in zip(q, qd, qdd)])


def effort_error_bound(model, q, qd, velocity_error, acceleration_error):
    """
    Return per sample and joint the largest |tau(q, qd + e, qdd + a) - tau(q, qd, qdd)|.

    tau is linear in qdd (M(q), armature included), so a contributes at most |M| |a|. Its
    velocity term h(qd) = C(q, qd) qd is quadratic with the symmetric bilinear form
    B(x, y) = C(q, x) y (Christoffel symbols), so h(qd + e) - h(qd) = 2 C(q, qd) e + C(q, e) e,
    at most 2 |C(q, qd)| |e| + sum_jk |Gamma_ijk| |e_j| |e_k| with Gamma_ijk = C(q, u_k)_ij.
    Friction viscous qd + coulomb tanh(qd / s) is Lipschitz in qd with viscous + coulomb / s.

    :param velocity_error: bounds of |e| [rad/s | m/s], shape (samples, dof).
    :param acceleration_error: bounds of |a| [rad/s^2 | m/s^2], shape (samples, dof).
    """
    lipschitz = np.array([joint.viscous_friction + joint.coulomb_friction
                          / joint.smoothing_velocity for joint in model.joints])
    units = np.eye(model.dof)
    bound = np.empty(q.shape)
    for row, (position, velocity, e, a) in enumerate(zip(q, qd, velocity_error,
                                                         acceleration_error)):
        gamma = np.abs(np.stack([coriolis_matrix(model, position, unit) for unit in units],
                                axis=2))
        bound[row] = (np.abs(mass_matrix(model, position)) @ a
                      + 2 * np.abs(coriolis_matrix(model, position, velocity)) @ e
                      + np.einsum('ijk,j,k->i', gamma, e, e) + lipschitz * e)
    return bound


# --- Efforts: given rates exactly, derived rates within their bound -------------------------

def test_csv_with_rates_gives_the_core_efforts_and_their_terms(tmp_path, robot, capsys):
    time = jittered_time(1200)
    motion = write_motion(tmp_path / 'plan.csv', time)
    code, out, err = profile(capsys, '--params-file', robot, motion, '--output',
                             tmp_path / 'efforts.csv')
    assert (code, err) == (0, '')
    model = load_model(robot)
    q, qd, qdd = (sines(time, order) for order in range(3))
    comments, columns = read_output(tmp_path / 'efforts.csv')
    np.testing.assert_array_equal(columns['time'], time)
    effort = joint_columns(columns, 'effort')
    expected = core_efforts(model, q, qd, qdd)
    np.testing.assert_allclose(effort, expected, rtol=0, atol=1e-9)
    terms = {name: joint_columns(columns, name) for name in TERMS}
    scale = sum(np.abs(values) for values in terms.values())
    assert np.all(np.abs(sum(terms.values()) - effort) <= 1e-12 * (1 + scale))
    # Each term is what the core computes for it, not only their sum.
    for row in range(0, len(time), 97):
        np.testing.assert_allclose(terms['inertial'][row], mass_matrix(model, q[row]) @ qdd[row],
                                   rtol=0, atol=1e-9)
        np.testing.assert_allclose(terms['coriolis'][row],
                                   coriolis_matrix(model, q[row], qd[row]) @ qd[row],
                                   rtol=0, atol=1e-9)
        np.testing.assert_allclose(terms['gravity'][row], gravity_vector(model, q[row]),
                                   rtol=0, atol=1e-9)
        np.testing.assert_allclose(terms['friction'][row], friction_vector(model, qd[row]),
                                   rtol=0, atol=1e-9)
    assert all(np.abs(values).max() > 1e-2 for values in terms.values())  # all four at work
    assert comments[1] == 'velocity and acceleration from the input'
    assert comments[0] == (f'joint efforts of {robot} along {motion}: 1200 samples, t = '
                           f'{float(time[0])!r} to {float(time[-1])!r} s')
    assert 'not saturated' in comments[2]


def test_positions_only_give_efforts_within_the_derivation_bound(tmp_path, robot, capsys):
    # v_hat = W q with |W q - v| <= B(M4) (derivative_error_bound), and a_hat = W v_hat, so
    # |a_hat - a| <= |W v - a| + |W| |v_hat - v| <= B(M5) + |W| (B(M4) + rounding).
    time = jittered_time(1200, seed=5)
    motion = write_motion(tmp_path / 'recorded.csv', time, kinds=('position',))
    code, out, err = profile(capsys, '--params-file', robot, motion, '--output',
                             tmp_path / 'efforts.csv')
    assert (code, err) == (0, '')
    model = load_model(robot)
    q, qd, qdd = (sines(time, order) for order in range(3))
    weights = np.abs(derivative(time, np.eye(len(time))))
    velocity_error = np.column_stack([derivative_error_bound(time, bound) for bound in
                                      derivative_bound(4)]) + ROUNDING
    acceleration_error = (np.column_stack([derivative_error_bound(time, bound) for bound in
                                           derivative_bound(5)]) + weights @ velocity_error
                          + ROUNDING)
    bound = effort_error_bound(model, q, qd, velocity_error, acceleration_error) + 1e-9
    comments, columns = read_output(tmp_path / 'efforts.csv')
    error = np.abs(joint_columns(columns, 'effort') - core_efforts(model, q, qd, qdd))
    assert np.all(error <= bound)
    exact = np.abs(core_efforts(model, q, qd, qdd)).max()
    assert bound[10:-10].max() < 1e-3 * exact  # a bound worth having away from the ends
    assert comments[1:3] == [
        'velocity derived from position by a zero-phase local degree-3 least-squares fit over '
        '9 samples (Savitzky-Golay)',
        'acceleration derived from derived velocity by a zero-phase local degree-3 '
        'least-squares fit over 9 samples (Savitzky-Golay)']
    assert comments[1] in out and comments[2] in out


def _joint_state(store, stamp_ns, names, position, velocity):
    return joint_state(store, stamp_ns, names, position, velocity, frame_id='base')


def shuffled_joint_states(stamps, position, velocity):
    """Return (receive stamp, JointState) naming the arm's joints in changing orders."""
    typestore = _typestore()
    rng = np.random.default_rng(1)
    extra = ['gripper_left', 'gripper_right']
    messages = []
    for number, stamp in enumerate(stamps.tolist()):
        if number % 40 == 0:
            order = rng.permutation(len(JOINTS) + len(extra))
            names = [(list(JOINTS) + extra)[place] for place in order]
        values = [np.concatenate([array[number], [0.04, -0.04]])[order]
                  for array in (position, velocity)]
        messages.append((stamp + 3_000, _joint_state(typestore, stamp, names, *values)))
        if number % 9 == 4:  # the gripper's own publisher on the same topic
            messages.append((stamp + 4_000, _joint_state(typestore, stamp + 1, extra,
                                                         [0.04, -0.04], [0.0, 0.0])))
    return messages


@pytest.mark.parametrize('storage, form', [('mcap', 'directory'), ('sqlite3', 'file')])
def test_recorded_bag_and_its_csv_export(tmp_path, robot, capsys, storage, form):
    from rosbags.highlevel import AnyReader
    rng = np.random.default_rng(2)
    stamps = T0_NS + np.cumsum(rng.integers(1_800_000, 2_200_001, 1000))
    time = (stamps - stamps[0]) * 1e-9  # as the reader counts it
    q, qd, qdd = (sines(time, order) for order in range(3))
    bag = write_bag(tmp_path / 'recorded', storage, {
        '/arm/joint_states': (JOINT_STATE, shuffled_joint_states(stamps, q, qd))})
    if form == 'file':
        (storage_file,) = bag.glob('*.db3')
        bag = shutil.copy(storage_file, tmp_path / 'recorded.db3')
    code, out, err = profile(capsys, '--params-file', robot, bag, '--topic', '/arm/joint_states',
                             '--output', tmp_path / 'from_bag.csv', '--output-bag',
                             tmp_path / 'torques')
    assert (code, err) == (0, '')
    assert out.splitlines()[-2:] == [f'wrote {tmp_path / "from_bag.csv"}',
                                     f'wrote {tmp_path / "torques"}']
    model = load_model(robot)
    comments, columns = read_output(tmp_path / 'from_bag.csv')
    effort = joint_columns(columns, 'effort')
    # The tool is the core on the recording's rates...
    completed = complete(read_recording(bag, JOINTS, '/arm/joint_states'))
    np.testing.assert_allclose(effort, core_efforts(model, completed.position, completed.velocity,
                                                    completed.acceleration), rtol=0, atol=1e-9)
    # ...and within the derivation's bound of the exact efforts: |a_hat - a| <= B(M5), and tau
    # is linear in qdd.
    acceleration_error = np.column_stack([derivative_error_bound(time, bound) for bound in
                                          derivative_bound(5)]) + ROUNDING
    bound = effort_error_bound(model, q, qd, np.zeros(q.shape), acceleration_error) + 1e-9
    assert np.all(np.abs(effort - core_efforts(model, q, qd, qdd)) <= bound)
    assert comments[1] == f'time [s] counts from the first header stamp, {stamps[0] // 10**9}.' \
                          f'{stamps[0] % 10**9:09d} s'
    skipped = sum(1 for number in range(len(stamps)) if number % 9 == 4)
    assert f'{skipped} /arm/joint_states messages without any model joint skipped' in comments

    with AnyReader([tmp_path / 'torques']) as reader:
        (connection,) = reader.connections
        assert (connection.topic, connection.msgtype) == ('/joint_torques', JOINT_STATE)
        messages = [reader.deserialize(raw, connection.msgtype)
                    for _, _, raw in reader.messages()]
    assert [message.header.stamp.sec * 10**9 + message.header.stamp.nanosec
            for message in messages] == stamps.tolist()
    assert all(message.name == list(JOINTS) for message in messages)
    np.testing.assert_array_equal([message.effort for message in messages], effort)
    np.testing.assert_array_equal([message.position for message in messages], q)
    np.testing.assert_array_equal([message.velocity for message in messages], qd)

    # The recording exported as CSV gives the same efforts, bit for bit.
    export = tmp_path / 'export.csv'
    write_csv(export, time, {**{f'position.{joint}': q[:, k] for k, joint in enumerate(JOINTS)},
                             **{f'velocity.{joint}': qd[:, k] for k, joint in enumerate(JOINTS)}})
    code, _, err = profile(capsys, '--params-file', robot, export, '--output',
                           tmp_path / 'from_csv.csv')
    assert (code, err) == (0, '')
    np.testing.assert_array_equal(joint_columns(read_output(tmp_path / 'from_csv.csv')[1],
                                                'effort'), effort)


# --- The summary and the limits --------------------------------------------------------------

ROW = re.compile(r'^(\w+)\s+(\S+) (N m|N  )\s+(\S+)\s+(\S+) (N m|N  )\s+(\S+) (rad/s|m/s  )\s+'
                 r'(\S+) W\s+(?:(\S+) (N m|N  )\s+(\S+) %|none\s+-)$')


def summary_table(out):
    """Return {joint: the numbers of its row} of the printed summary."""
    rows = {}
    for line in out.splitlines():
        match = ROW.match(line)
        if match:
            values = match.groups()
            rows[values[0]] = {
                'peak': float(values[1]), 'at': float(values[3]), 'rms': float(values[4]),
                'speed': float(values[6]), 'power': float(values[8]),
                'limit': None if values[9] is None else float(values[9]),
                'share': None if values[11] is None else float(values[11])}
    return rows


def numpy_summary(time, effort, velocity, limits):
    peak = np.abs(effort).max(axis=0)
    return {'peak': peak, 'at': time[np.argmax(np.abs(effort), axis=0)],
            'rms': np.sqrt(np.trapezoid(effort ** 2, time, axis=0) / (time[-1] - time[0])),
            'speed': np.abs(velocity).max(axis=0),
            'power': np.abs(effort * velocity).max(axis=0), 'share': 100 * peak / limits}


def test_summary_numbers_are_numpys_on_the_same_efforts(tmp_path, capsys):
    limits = (40.0, None, 30.0, 2.0, None, 0.5)
    robot = write_robot(tmp_path / 'limited.yaml', limits)
    time = jittered_time(1500, seed=8)
    motion = write_motion(tmp_path / 'plan.csv', time)
    code, out, err = profile(capsys, '--params-file', robot, motion, '--output',
                             tmp_path / 'efforts.csv')
    assert (code, err) == (0, '')
    effort = joint_columns(read_output(tmp_path / 'efforts.csv')[1], 'effort')
    limit_array = np.array([math.inf if limit is None else limit for limit in limits])
    expected = numpy_summary(time, effort, sines(time, 1), limit_array)
    table = summary_table(out)
    assert list(table) == list(JOINTS)
    for place, joint in enumerate(JOINTS):
        row = table[joint]
        for key in ('peak', 'at', 'rms', 'speed', 'power'):
            assert row[key] == pytest.approx(expected[key][place], abs=5.01e-5), (joint, key)
        if limits[place] is None:
            assert row['limit'] is None and row['share'] is None
        else:
            assert row['limit'] == limits[place]
            assert row['share'] == pytest.approx(expected['share'][place], abs=0.0501)
    # The summary's own numbers, unrounded.
    summary = summarize(time, effort, sines(time, 1), limit_array)
    for key, name in (('peak', 'peak'), ('at', 'peak_time'), ('rms', 'rms'),
                      ('speed', 'peak_speed'), ('power', 'peak_power')):
        np.testing.assert_allclose(getattr(summary, name), expected[key], rtol=1e-12, atol=0)
    limited = np.isfinite(limit_array)
    np.testing.assert_allclose(100 * summary.share[limited], expected['share'][limited],
                               rtol=1e-12)
    assert np.isnan(summary.share[~limited]).all()


def test_check_limits_exits_3_naming_the_joint_and_time(tmp_path):
    time = np.linspace(0.0, 3.0, 1501)
    motion = write_motion(tmp_path / 'plan.csv', time)
    model = load_model(write_robot(tmp_path / 'free.yaml'))
    effort = core_efforts(model, *(sines(time, order) for order in range(3)))
    peak = np.abs(effort).max(axis=0)
    # joint2 and joint4 at 80 % of their peaks: exceeded; the others with room.
    limits = [1.5 * peak[0], 0.8 * peak[1], 1.5 * peak[2], 0.8 * peak[3], None, 1.01 * peak[5]]
    over = write_robot(tmp_path / 'over.yaml', limits)
    result = run_script('--params-file', over, motion, '--check-limits')
    assert result.returncode == 3, result.stderr
    assert set(summary_table(result.stdout)) == set(JOINTS)
    lines = result.stderr.splitlines()
    assert len(lines) == 2
    for line, joint in zip(lines, (1, 3)):
        exceeding = np.flatnonzero(np.abs(effort[:, joint]) > limits[joint])
        first, most = exceeding[0], np.argmax(np.abs(effort[:, joint]))
        assert line.startswith(
            f'torque_profile: joint{joint + 1} exceeds its effort limit {limits[joint]:g} N m '
            f'at t = {float(time[first])!r} s (tau = '), line
        assert (f'; {len(exceeding)} of 1501 samples exceed it, the most at t = '
                f'{float(time[most])!r} s') in line

    within = write_robot(tmp_path / 'within.yaml', [1.01 * value for value in peak])
    result = run_script('--params-file', within, motion, '--check-limits')
    assert (result.returncode, result.stderr) == (0, '')
    assert len(summary_table(result.stdout)) == 6


def test_check_limits_on_a_bag_names_the_stamp(tmp_path, capsys):
    stamps = T0_NS + 2_000_000 * np.arange(300)
    time = (stamps - stamps[0]) * 1e-9
    bag = write_bag(tmp_path / 'bag', 'mcap', {'/joint_states': (JOINT_STATE, [
        (int(stamp), _joint_state(_typestore(), stamp, JOINTS, q, qd))
        for stamp, q, qd in zip(stamps, sines(time), sines(time, 1))])})
    robot = write_robot(tmp_path / 'weak.yaml', (0.01,) + (None,) * 5)
    code, out, err = profile(capsys, '--params-file', robot, bag, '--check-limits')
    assert code == 3
    assert err.startswith('torque_profile: joint1 exceeds its effort limit 0.01 N m at t = 0 s '
                          '(stamp 1700000000.123456789 s) (tau = ')
    assert 'the most at t = ' in err and ' s (stamp 1700000000.' in err


def test_a_bags_times_are_its_stamps_without_float_round_off(tmp_path, capsys):
    stamps = T0_NS + 50_000_000 * np.arange(13)  # 0 to 0.6 s, 50 ms apart
    time = (stamps - stamps[0]) * 1e-9
    assert time[-1] != 0.6  # 0.6000000000000001 as a float
    bag = write_bag(tmp_path / 'bag', 'mcap', {'/joint_states': (JOINT_STATE, [
        (int(stamp), _joint_state(_typestore(), stamp, JOINTS, q, qd))
        for stamp, q, qd in zip(stamps, sines(time), sines(time, 1))])})
    code, out, err = profile(capsys, '--params-file', write_robot(tmp_path / 'robot.yaml'), bag)
    assert (code, err) == (0, '')
    assert out.splitlines()[0] == (f'joint efforts of {tmp_path / "robot.yaml"} along '
                                   f'{tmp_path / "bag"}: 13 samples, t = 0 to 0.6 s')


# --- The plot --------------------------------------------------------------------------------

def _near(image, colour, tolerance=0.12):
    """Return how many pixels of ``image`` (RGB in [0, 1]) lie near ``colour`` ('#rrggbb')."""
    rgb = np.array([int(colour[place:place + 2], 16) for place in (1, 3, 5)]) / 255
    return int((np.abs(image[:, :, :3] - rgb).max(axis=2) < tolerance).sum())


def _panels(image):
    """Count the plot panels: bands of rows framed by long runs of the axes' black spines."""
    dark = (image[:, :, :3].max(axis=2) < 0.2).mean(axis=1) > 0.6
    edges = np.flatnonzero(np.diff(dark.astype(int)) == 1)
    return len(edges) // 2  # a top and a bottom spine per panel


def test_plot_shows_every_joint_its_terms_and_limits(tmp_path, robot, capsys):
    import matplotlib.image

    time = jittered_time(1000, seed=9)
    motion = write_motion(tmp_path / 'plan.csv', time)
    model = load_model(robot)
    peak = np.abs(core_efforts(model, *(sines(time, order) for order in range(3)))).max(axis=0)
    limited = write_robot(tmp_path / 'limited.yaml', 1.2 * peak)
    code, out, err = profile(capsys, '--params-file', limited, motion, '--plot',
                             tmp_path / 'profile.png')
    assert (code, err) == (0, '')
    assert out.splitlines()[-1] == f'wrote {tmp_path / "profile.png"}'
    assert sorted(entry.name for entry in tmp_path.iterdir()) == [
        'limited.yaml', 'plan.csv', 'profile.png']
    image = matplotlib.image.imread(tmp_path / 'profile.png')
    height, width, _ = image.shape
    assert width == 10 * PLOT_DPI and 6 * 100 < height < 6 * 200
    for _, label, colour in PLOT_LINES:
        assert _near(image, colour) > 200, label
    assert _near(image, LIMIT_COLOUR) > 200
    assert len(np.unique((image[:, :, :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)) > 50
    assert _panels(image) == 6
    # Fewer joints, fewer panels: the count is the plot's, not a constant.
    planar = ROOT / 'config' / 'planar_2r.yaml'
    two = tmp_path / 'two.csv'
    write_csv(two, time, {'position.shoulder': sines(time)[:, 0],
                          'position.elbow': sines(time)[:, 1]})
    assert profile(capsys, '--params-file', planar, two, '--plot', tmp_path / 'two.png')[0] == 0
    assert _panels(matplotlib.image.imread(tmp_path / 'two.png')) == 2


def test_long_plots_keep_every_peak():
    from inverse_dynamics.offline.profiles import _envelope
    rng = np.random.default_rng(3)
    time = np.arange(123_457) * 1e-3
    values = rng.standard_normal(len(time))
    thinned_time, thinned = _envelope(time, values)
    assert len(thinned) < 5000
    assert np.all(np.diff(thinned_time) >= 0)
    np.testing.assert_array_equal(values[np.searchsorted(time, thinned_time)], thinned)
    # A sample that is the largest (smallest) within 0.1 % of the recording either side is
    # drawn: the peaks of a pixel column's width survive.
    width = len(values) // 1000
    padded = np.pad(values, width, mode='edge')
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * width + 1)
    for extreme in (windows.max(axis=1), windows.min(axis=1)):
        peaks = np.flatnonzero(values == extreme)
        assert len(peaks) > 100
        assert set(time[peaks]) <= set(thinned_time)


def test_a_failing_plot_write_leaves_nothing(tmp_path):
    time = jittered_time(1000)
    motion = write_motion(tmp_path / 'plan.csv', time)
    robot = write_robot(tmp_path / 'robot.yaml')
    import matplotlib.font_manager  # noqa: F401 - its cache is written here, not below the limit

    code = ('import resource, signal, sys\n'
            'signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n'
            'resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 14, 1 << 14))\n'
            'from inverse_dynamics.tools.torque_profile import main\n'
            'sys.exit(main(sys.argv[1:]))\n')
    result = subprocess.run([sys.executable, '-c', code, '--params-file', robot, motion,
                             '--plot', str(tmp_path / 'profile.png')], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 1
    assert result.stderr == (f'torque_profile: error: --plot: {tmp_path / "profile.png"}: '
                             'cannot write: File too large\n')
    assert sorted(entry.name for entry in tmp_path.iterdir()) == ['plan.csv', 'robot.yaml']


# --- A terminal --------------------------------------------------------------------------------

def _on_a_terminal(args):
    """Run the console script with stderr on a pseudo-terminal; return (code, stdout, bytes)."""
    main_side, child_side = pty.openpty()
    try:
        process = subprocess.Popen([console_script('torque_profile'), *map(str, args)],
                                   stdout=subprocess.PIPE, stderr=child_side, text=True)
        os.close(child_side)
        out, _ = process.communicate(timeout=120)
        terminal = b''
        while True:
            try:
                chunk = os.read(main_side, 65536)
            except OSError:  # EIO: the terminal is gone with its last writer
                break
            if not chunk:
                break
            terminal += chunk
    finally:
        os.close(main_side)
    return process.returncode, out, terminal


def test_long_inputs_show_a_progress_bar_on_a_terminal_only(tmp_path):
    planar = ROOT / 'config' / 'planar_2r.yaml'
    for name, samples in (('long', 25_000), ('short', 20_000)):
        time = np.arange(samples) * 1e-3
        write_csv(tmp_path / f'{name}.csv', time, {'position.shoulder': np.sin(time),
                                                   'position.elbow': np.cos(time)})
    args = ['--params-file', planar, tmp_path / 'long.csv', '--output', tmp_path / 'out.csv']
    piped = run_script(*args)
    assert (piped.returncode, piped.stderr) == (0, '')
    code, out, terminal = _on_a_terminal(args)
    assert (code, out) == (0, piped.stdout)
    bars = re.findall(rb'\rtorque_profile: \[([#.]{30})\] +(\d+) % ([A-Za-z ]+?) *(?=\r)',
                      terminal)
    labels = [label.decode() for _, _, label in bars]
    for step in ('deriving rates', 'efforts', 'terms', 'writing the CSV'):
        assert step in labels, terminal
    shares = [int(share) for _, share, _ in bars]
    assert shares == sorted(shares) and shares[-1] == 100, shares
    assert bars[-1][0] == b'#' * 30
    assert terminal.endswith(b'\r'), terminal  # wiped: the next line starts clean
    # 20 000 samples are not more than 20 000: nothing on the terminal.
    code, _, terminal = _on_a_terminal(['--params-file', planar, tmp_path / 'short.csv'])
    assert (code, terminal) == (0, b'')


# --- Bad inputs: one message each, nothing written ---------------------------------------------

HEADER = 'time,' + ','.join(f'position.{joint}' for joint in JOINTS)


def _csv(body):
    def make(tmp_path):
        path = tmp_path / 'bad.csv'
        path.write_text(body)
        return [path]
    return make


def _ok_csv(extra=(), samples=40, kinds=('position',)):
    def make(tmp_path):
        return [write_motion(tmp_path / 'plan.csv', np.arange(samples) * 0.01 - 0.05, kinds),
                *extra]
    return make


def _bag(messages=None, topics=None, corrupt=False):
    def make(tmp_path):
        typestore = _typestore()
        content = topics(typestore) if topics else {'/joint_states': (JOINT_STATE, [
            (T0_NS + number, _joint_state(typestore, T0_NS + number * 10**6, names, q, q))
            for number, (names, q) in enumerate(messages)])}
        bag = write_bag(tmp_path / 'bad_bag', 'mcap', content)
        if corrupt:
            (storage,) = bag.glob('*.mcap')
            storage.write_bytes(storage.read_bytes()[:len(storage.read_bytes()) // 2])
        return [bag]
    return make


def _other_topics(typestore):
    string = typestore.types['std_msgs/msg/String']
    return {'/arm/joint_states': (JOINT_STATE, [(T0_NS, _joint_state(
        typestore, T0_NS, JOINTS, np.zeros(6), np.zeros(6)))]),
        '/chatter': ('std_msgs/msg/String', [(T0_NS, string(data='x'))])}


Q = list(np.linspace(0.1, 0.6, 6))
NAN_Q = Q[:4] + [math.nan] + Q[5:]
ROWS = ''.join(f'{0.01 * row},' + ','.join(['0.1'] * 6) + '\n' for row in range(3))
BAD_INPUTS = [
    # (what, make(tmp_path) -> [input, ...], extra arguments, expected message)
    ('missing column', _csv('time,' + ','.join(f'position.{joint}' for joint in JOINTS[:5])
                            + ',velocity.joint6\n0,1,2,3,4,5,6\n'), [],
     r'{0}: no position\.joint6 column \(every model joint needs one\); found: time, '
     r'position\.joint1, .*, velocity\.joint6'),
    ('missing joint', _bag(messages=[(JOINTS, Q), (JOINTS[1:], Q[1:])]), [],
     r'{0}: /joint_states message 1 \(stamp 1700000000\.124456789 s\): lacks joint joint1 '
     r'\(names: joint2, .*\)'),
    ('non-monotonic time', _csv(f'{HEADER}\n' + ROWS + '0.005,' + ','.join(['0.1'] * 6)), [],
     r'{0}: time must increase strictly, but line 5 \(time 0\.005\) comes after line 4 '
     r'\(time 0\.02\)'),
    ('non-finite in a CSV', _csv(f'{HEADER}\n' + ROWS + '0.05,0,0,nan,0,0,0\n'), [],
     r'{0}: line 5, column position\.joint3: must be finite, got nan'),
    ('non-finite in a bag', _bag(messages=[(JOINTS, Q)] * 3 + [(JOINTS, NAN_Q)]), [],
     r'{0}: position\.joint5 at t = 0\.003 s \(stamp 1700000000\.126456789 s\): must be '
     r'finite, got nan'),
    ('non-finite effort', _csv(f'{HEADER},' + ','.join(f'velocity.{joint}' for joint in JOINTS)
                               + ',' + ','.join(f'acceleration.{joint}' for joint in JOINTS)
                               + '\n0,' + ','.join(['0.1'] * 6) + ',' + ','.join(['1e200'] * 6)
                               + ',' + ','.join(['0'] * 6) + '\n1,' + ','.join(['0.1'] * 18)
                               + '\n'), [],
     r'{0}: effort\.joint1 at t = 0\.0 s: must be finite, got (-?inf|nan)'),
    ('unreadable bag', _bag(messages=[(JOINTS, Q)] * 50, corrupt=True), [],
     r'{0}: cannot read the bag: '),
    ('absent topic', _bag(topics=_other_topics), [],
     r'{0}: no topic /joint_states in the bag; topics: /arm/joint_states '
     r'\[sensor_msgs/msg/JointState\], /chatter \[std_msgs/msg/String\]'),
    ('too few samples to derive rates', _ok_csv(samples=5), [],
     r'{0}: 5 samples, too few to derive rates \(the differentiator needs at least 9\)'),
    ('no such input', lambda tmp_path: [tmp_path / 'nowhere.csv'], [],
     r'{0}: no such file or directory'),
    ('bad robot file', _ok_csv(), ['--params-file', 'no/such/robot.yaml'],
     r'no/such/robot\.yaml: cannot read: No such file or directory'),
    ('no limits to check', _ok_csv(), ['--check-limits'],
     r'--check-limits: {robot} sets no effort_limit, so there is nothing to check'),
    ('output bag exists', _ok_csv(), ['--output-bag', '{tmp}'],
     r'--output-bag: {tmp}: cannot write: it exists already; choose a new name \(a directory '
     r'is never replaced\)'),
    ('no output directory', _ok_csv(), ['--output', '{tmp}/missing/efforts.csv'],
     r'--output: {tmp}/missing/efforts\.csv: cannot write: the directory {tmp}/missing does not '
     r'exist'),
    ('plot format', _ok_csv(), ['--plot', '{tmp}/profile.png.bak'],
     r'--plot: {tmp}/profile\.png\.bak: the suffix chooses the image format, got \.bak; use '
     r'one of \.avif, .*\.png, .*\.svg'),
    ('stamps before 1970', _ok_csv(), ['--output-bag', '{tmp}/torques'],
     r'--output-bag: {0}: t = -0\.05 s cannot be a message stamp \(builtin_interfaces/Time '
     r'holds 0 to 2\^31 s\)'),
]


@pytest.mark.parametrize('make, extra, message', [case[1:] for case in BAD_INPUTS],
                         ids=[case[0] for case in BAD_INPUTS])
def test_bad_input_gives_one_line_and_writes_nothing(tmp_path, robot, capsys, make, extra,
                                                     message):
    inputs = make(tmp_path)
    before = sorted(entry.name for entry in tmp_path.iterdir())
    extra = [argument.format(tmp=tmp_path) for argument in extra]
    outputs = ['--output', tmp_path / 'out.csv', '--plot', tmp_path / 'out.png']
    arguments = ['--params-file', robot, inputs[0], *outputs, *extra]
    code, out, err = profile(capsys, *arguments)
    assert code == 1
    assert out == ''
    expected = message.format(re.escape(str(inputs[0])), robot=re.escape(robot),
                              tmp=re.escape(str(tmp_path)))
    assert re.fullmatch(f'torque_profile: error: {expected}.*\n', err), err
    assert err.count('\n') == 1
    assert sorted(entry.name for entry in tmp_path.iterdir()) == before


# Every optional library unimportable, as in an environment without them.
BLOCKED = """
import importlib.abc, sys
class Blocked(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {blocked!r}:
            raise ImportError(f'No module named {{name!r}}')
sys.meta_path.insert(0, Blocked())
from inverse_dynamics.tools.torque_profile import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize('what, blocked, arguments, message', [
    ('plot without matplotlib', ('matplotlib',), ['--plot', '{tmp}/out.png'],
     f'--plot: {MATPLOTLIB_HINT}'),
    ('bag output without rosbags', ('rosbags',), ['--output-bag', '{tmp}/bag'],
     f'--output-bag: {ROSBAGS_HINT}'),
    ('bag input without rosbags', ('rosbags',), ['{tmp}/some_bag.mcap'], ROSBAGS_HINT),
])
def test_a_missing_library_says_what_to_install(tmp_path, robot, what, blocked, arguments,
                                                message):
    motion = write_motion(tmp_path / 'plan.csv', np.arange(40) * 0.01)
    (tmp_path / 'some_bag.mcap').write_bytes(b'\x89MCAP0\r\n' + bytes(64))
    arguments = [argument.format(tmp=tmp_path) for argument in arguments]
    if not arguments[-1].endswith('.mcap'):
        arguments.append(motion)
    result = subprocess.run([sys.executable, '-c', BLOCKED.format(blocked=blocked),
                             '--params-file', robot, *arguments], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 1
    assert result.stdout == ''
    assert result.stderr == f'torque_profile: error: {message.format(tmp=tmp_path)}\n'


def test_csv_to_summary_and_csv_need_neither_matplotlib_nor_rosbags(tmp_path, robot):
    motion = write_motion(tmp_path / 'plan.csv', np.arange(40) * 0.01)
    result = subprocess.run([sys.executable, '-c', BLOCKED.format(blocked=(
        'matplotlib', 'rosbags', 'sympy', 'scipy')), '--params-file', robot, motion,
        '--output', str(tmp_path / 'efforts.csv')], capture_output=True, text=True, timeout=120)
    assert (result.returncode, result.stderr) == (0, '')
    assert len(summary_table(result.stdout)) == 6
    assert (tmp_path / 'efforts.csv').is_file()


def test_usage_errors_exit_2():
    result = run_script('plan.csv')
    assert result.returncode == 2
    assert 'the following arguments are required: --params-file' in result.stderr
    assert 'Traceback' not in result.stderr


# --- The walk-through in doc/motor_sizing.md ---------------------------------------------------

WALK_THROUGH = ROOT / 'doc' / 'motor_sizing.md'


def _walk_through_blocks():
    """Yield (commands, the text block right after them or None) of the document's sh blocks."""
    fenced = list(re.finditer(r'^```([a-z]*)\n(.*?)^```\n', WALK_THROUGH.read_text(),
                              flags=re.S | re.M))
    for place, match in enumerate(fenced):
        if match.group(1) != 'sh':
            continue
        following = fenced[place + 1] if place + 1 < len(fenced) else None
        adjacent = following is not None and following.start() == match.end() \
            and following.group(1) == 'text'
        yield match.group(2), following.group(2) if adjacent else None


def test_the_motor_sizing_walk_through_runs_as_written(tmp_path):
    import matplotlib.image

    # The commands run from the repository root; here a copy of its layout, so that the plot
    # they make is compared with the committed one instead of overwriting it.
    for name in ('config', 'scripts'):
        (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / '.venv').symlink_to(sys.prefix)
    (tmp_path / 'doc').mkdir()
    state = ''
    shown = 0
    for commands, expected in _walk_through_blocks():
        if commands.startswith('source '):
            state += commands
            continue
        result = subprocess.run(['bash', '-c', state + commands], cwd=tmp_path,
                                capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, commands + result.stdout + result.stderr
        if expected is not None:
            assert result.stdout == expected, commands
            shown += 1
        else:
            assert result.stdout == '', commands
    assert shown >= 2
    made = matplotlib.image.imread(tmp_path / 'doc' / 'motor_sizing.png')
    committed = matplotlib.image.imread(ROOT / 'doc' / 'motor_sizing.png')
    assert made.shape == committed.shape
    assert (np.abs(made - committed).max(axis=2) > 0.05).mean() < 1e-3
    assert (ROOT / 'doc' / 'motor_sizing.png').stat().st_size < 160_000
