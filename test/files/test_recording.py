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
Recordings: bag and CSV round trips, the differentiator against closed forms, bad inputs.

Bags are written here with rosbags itself (both storage formats), so the reader is checked
against an independent writer; every file is made in tmp_path.
"""

import math
import os
from pathlib import Path
import re
import shutil
import subprocess
import sys
import textwrap

from bags import JOINT_STATE, joint_state as _joint_state, typestore as _typestore, write_bag
from inverse_dynamics import ConfigError, load_model
from inverse_dynamics.offline.bags import write_joint_state_bag
from inverse_dynamics.offline.csv_files import write_csv
from inverse_dynamics.offline.recording import (
    complete, derivative, derivative_error_bound, read_recording)
import numpy as np
import pytest

CONFIG = Path(__file__).resolve().parents[2] / 'config'
JOINTS = ('shoulder', 'elbow', 'wrist')
T0_NS = 1_700_000_000_123_456_789  # a realistic epoch stamp: float64 seconds would lose ns


def _trajectory(samples, seed=0):
    rng = np.random.default_rng(seed)
    stamps = T0_NS + np.cumsum(rng.integers(900_000, 1_100_001, samples))
    position, velocity, effort = rng.standard_normal((3, samples, len(JOINTS)))
    return stamps, position, velocity, effort


def _shuffled_joint_states(stamps, position, velocity, effort, typestore, gripper_every=7):
    """Return (receive stamp, JointState) pairs naming the joints in changing orders."""
    rng = np.random.default_rng(1)
    extra = ['gripper_left', 'gripper_right']
    messages = []
    for number, stamp in enumerate(stamps):
        if number % 50 == 0:  # a new layout now and then: the reader caches per name tuple
            names = list(JOINTS) + extra
            order = rng.permutation(len(names))
            names = [names[place] for place in order]
        values = [np.concatenate([array[number], [99.0, -99.0]])[order]
                  for array in (position, velocity, effort)]
        messages.append((int(stamp) + 5_000, _joint_state(typestore, stamp, names, *values)))
        if number % gripper_every == 3:
            # Another publisher on the same topic, with none of the arm's joints.
            messages.append((int(stamp) + 6_000, _joint_state(
                typestore, stamp + 1, extra, [0.01, 0.02])))
    return messages


def _bag_reader(monkeypatch, reader):
    """Make read_recording use ``reader``; return the list of the compiled pass's results."""
    from inverse_dynamics.offline import bags
    compiled = bags._cdr_joint_states
    results = []

    def spy(raws):
        results.append(compiled(raws) if reader == 'compiled' else None)
        return results[-1]
    monkeypatch.setattr(bags, '_cdr_joint_states', spy)
    return results


# The compiled CDR pass and rosbags' deserializer (its fallback) give the same recording.
@pytest.mark.parametrize('reader', ['compiled', 'deserializer'])
@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_bag_round_trip_by_name_and_csv_export(tmp_path, monkeypatch, storage, reader):
    stamps, position, velocity, effort = _trajectory(400)
    typestore = _typestore()
    messages = _shuffled_joint_states(stamps, position, velocity, effort, typestore)
    bag = write_bag(tmp_path / 'input', storage, {
        '/joint_states': (JOINT_STATE, messages),
        '/other': ('std_msgs/msg/String', [(int(T0_NS), typestore.types['std_msgs/msg/String'](
            data='x'))]),
    })
    passes = _bag_reader(monkeypatch, reader)
    recording = read_recording(bag, JOINTS)
    assert len(passes) == 1 and (passes[0] is not None) == (reader == 'compiled')
    assert recording.joint_names == JOINTS
    np.testing.assert_array_equal(recording.stamps_ns, stamps)
    assert recording.stamps_ns.dtype == np.int64
    np.testing.assert_array_equal(recording.position, position)
    np.testing.assert_array_equal(recording.velocity, velocity)
    np.testing.assert_array_equal(recording.effort, effort)
    assert recording.acceleration is None
    np.testing.assert_array_equal(recording.time, (stamps - stamps[0]) * 1e-9)
    skipped = sum(1 for _, message in messages if 'shoulder' not in message.name)
    assert skipped > 0
    assert recording.notes == (f'{skipped} /joint_states messages without any model joint '
                               'skipped',)

    export = tmp_path / 'export.csv'
    columns = {f'{kind}.{joint}': getattr(recording, kind)[:, place]
               for kind in ('position', 'velocity', 'effort')
               for place, joint in enumerate(JOINTS)}
    write_csv(export, recording.time, columns, header_comments=['exported', 'from a bag'])
    again = read_recording(export, JOINTS)
    for kind in ('time', 'position', 'velocity', 'effort'):
        assert getattr(again, kind).tobytes() == getattr(recording, kind).tobytes(), kind
    assert again.acceleration is None


def test_big_endian_and_odd_messages_read_as_rosbags_reads_them(tmp_path, monkeypatch):
    # Big-endian CDR goes to rosbags' deserializer; frame ids and names of every length (CDR
    # padding), empty arrays and unicode names take the compiled pass, with the same values.
    typestore = _typestore()
    stamps, position, velocity, effort = _trajectory(30, seed=5)
    messages = []
    for number, stamp in enumerate(stamps):
        message = _joint_state(typestore, stamp, JOINTS + ('é' * (number % 5),),
                               np.append(position[number], 1.5),
                               np.append(velocity[number], 2.5) if number % 2 else ())
        message.header.frame_id = 'f' * (number % 9)
        messages.append((int(stamp), message))
    little = write_bag(tmp_path / 'little', 'mcap', {'/joint_states': (JOINT_STATE, messages)})
    big = write_bag(tmp_path / 'big', 'mcap', {'/joint_states': (JOINT_STATE, messages)},
                    little_endian=False)
    passes = _bag_reader(monkeypatch, 'compiled')
    from_big = read_recording(big, JOINTS)
    from_little = read_recording(little, JOINTS)
    assert passes[0] is None and passes[1] is not None
    for recording in (from_big, from_little):
        np.testing.assert_array_equal(recording.position, position)
        np.testing.assert_array_equal(recording.stamps_ns, stamps)
        assert recording.velocity is None and recording.effort is None
    assert passes[1].names(4) == JOINTS + ('éééé',)
    assert passes[1].same_names.tolist() == [False] + [False] * 29


@pytest.mark.parametrize('storage, suffix', [('mcap', '.mcap'), ('sqlite3', '.db3')])
def test_single_storage_file_is_recognised_by_content(tmp_path, storage, suffix):
    stamps, position, velocity, effort = _trajectory(30)
    typestore = _typestore()
    bag = write_bag(tmp_path / 'bag', storage, {'/arm/joint_states': (JOINT_STATE, [
        (int(stamp), _joint_state(typestore, stamp, JOINTS, position[number]))
        for number, stamp in enumerate(stamps)])})
    (storage_file,) = bag.glob('*' + suffix)
    for copy in (tmp_path / ('plain' + suffix), tmp_path / 'no_extension',
                 tmp_path / 'misleading.csv'):
        shutil.copy(storage_file, copy)
        recording = read_recording(copy, JOINTS, topic='/arm/joint_states')
        np.testing.assert_array_equal(recording.position, position)
        np.testing.assert_array_equal(recording.stamps_ns, stamps)
        assert recording.velocity is None and recording.effort is None


def test_csv_named_like_a_bag_is_read_as_csv(tmp_path):
    path = tmp_path / 'looks_like.mcap'
    path.write_text('time,position.shoulder,position.elbow,position.wrist\n0,1,2,3\n1,4,5,6\n')
    recording = read_recording(path, JOINTS)
    np.testing.assert_array_equal(recording.position, [[1, 2, 3], [4, 5, 6]])


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_written_bag_carries_the_stamps_and_values(tmp_path, storage):
    from rosbags.highlevel import AnyReader
    stamps, position, velocity, effort = _trajectory(50, seed=3)
    path = tmp_path / 'torques'
    write_joint_state_bag(path, stamps, JOINTS, position, velocity, effort, storage=storage)
    assert sorted(entry.name for entry in tmp_path.iterdir()) == ['torques']
    with AnyReader([path]) as reader:
        (connection,) = reader.connections
        assert (connection.topic, connection.msgtype) == ('/joint_torques', JOINT_STATE)
        for number, (_, received, raw) in enumerate(reader.messages()):
            message = reader.deserialize(raw, connection.msgtype)
            stamp = message.header.stamp
            assert stamp.sec * 1_000_000_000 + stamp.nanosec == stamps[number] == received
            assert message.name == list(JOINTS)
            np.testing.assert_array_equal(message.effort, effort[number])
    again = read_recording(path, JOINTS, topic='/joint_torques')
    np.testing.assert_array_equal(again.stamps_ns, stamps)
    for kind, values in (('position', position), ('velocity', velocity), ('effort', effort)):
        np.testing.assert_array_equal(getattr(again, kind), values)


def test_bag_without_velocity_and_effort_has_none(tmp_path):
    stamps, position, _, _ = _trajectory(20)
    path = tmp_path / 'positions_only'
    write_joint_state_bag(path, stamps, JOINTS, position, None, None, topic='/joint_states')
    recording = read_recording(path, JOINTS)
    np.testing.assert_array_equal(recording.position, position)
    assert recording.velocity is None and recording.effort is None


def test_zero_header_stamps_fall_back_to_receive_time(tmp_path):
    typestore = _typestore()
    received = [int(T0_NS) + number * 1_000_000 for number in range(5)]
    bag = write_bag(tmp_path / 'unstamped', 'mcap', {'/joint_states': (JOINT_STATE, [
        (stamp, _joint_state(typestore, 0, JOINTS, [number, 0.0, 0.0]))
        for number, stamp in enumerate(received)])})
    recording = read_recording(bag, JOINTS)
    np.testing.assert_array_equal(recording.stamps_ns, received)
    assert 'header stamps are all zero: time is the bag receive time' in recording.notes


def test_csv_columns_by_name_with_bom_comments_extra_columns_and_crlf(tmp_path):
    model = load_model(CONFIG / 'planar_2r.yaml')
    first, second = model.joint_names
    path = tmp_path / 'recording.csv'
    path.write_bytes(
        f'\ufeff# recorded on the bench\r\n\r\nnote,position.{second},time,effort.{first},'
        f'position.{first},effort.{second},position.unused\r\n'
        f'7,0.5,0.0,1.5,0.25,2.5,9\r\n\r\n8,0.75,0.01,1.75,0.125,2.75,9\r\n'.encode())
    recording = read_recording(path, model.joint_names)
    np.testing.assert_array_equal(recording.time, [0.0, 0.01])
    np.testing.assert_array_equal(recording.position, [[0.25, 0.5], [0.125, 0.75]])
    np.testing.assert_array_equal(recording.effort, [[1.5, 2.5], [1.75, 2.75]])
    assert recording.velocity is None and recording.acceleration is None
    np.testing.assert_array_equal(recording.stamps_ns, [0, 10_000_000])
    assert recording.source == str(path)
    with pytest.raises(ValueError):
        recording.position[0, 0] = 1.0


def test_write_csv_is_exact_for_awkward_values(tmp_path):
    values = np.array([0.1, 1 / 3, -0.0, 5e-324, 1.7976931348623157e308, 1e-7, 123456789.125,
                       np.nextafter(1.0, 2.0), -2.2250738585072014e-308, 1e22])
    time = np.arange(len(values), dtype=float)
    path = tmp_path / 'exact.csv'
    columns = {f'position.{joint}': values * sign for joint, sign in zip(JOINTS, (1, -1, 1))}
    write_csv(path, time, columns)
    recording = read_recording(path, JOINTS)
    assert recording.position.tobytes() == np.column_stack(list(columns.values())).tobytes()


def _random_decimals(rng, count, max_digits, max_exponent):
    """Return decimal strings of 1..max_digits digits, random point, sign and exponent."""
    strings = []
    for _ in range(count):
        digits = ''.join(rng.choice(list('0123456789'), int(rng.integers(1, max_digits + 1))))
        point = int(rng.integers(0, len(digits) + 1))
        text = f'{digits[:point]}.{digits[point:]}' if rng.random() < 0.7 else digits
        text = text if text != '.' else '0'
        if rng.random() < 0.8:
            text += f'{rng.choice(["e", "E"])}{int(rng.integers(-max_exponent, max_exponent))}'
        strings.append(str(rng.choice(['', '-', '+'])) + text)
    return strings


def _near_midpoints(values):
    """Return decimals within 1e-30 (relative) of the midpoints between doubles and their next."""
    from decimal import Context, Decimal
    exact = Context(prec=1000)  # a double's midpoint has at most 770 significant digits
    texts = []
    for value in values:
        midpoint = exact.divide(exact.add(Decimal(value), Decimal(np.nextafter(value, np.inf))), 2)
        texts += [f'{midpoint:.30e}', f'{midpoint:.17e}']
    return texts


def _read_column(path, texts):
    path.write_text('time,position.q\n' + ''.join(f'{row},{text}\n'
                                                  for row, text in enumerate(texts)))
    return read_recording(path, ['q']).position[:, 0]


def test_csv_numbers_are_correctly_rounded_in_every_form(tmp_path, monkeypatch):
    # Plain numbers never need np.loadtxt: the fast parser rounds them as float() does.
    def refuse(*args, **kwargs):
        raise AssertionError('np.loadtxt called for a plain numeric file')
    monkeypatch.setattr(np, 'loadtxt', refuse)
    rng = np.random.default_rng(11)
    values = rng.standard_normal(20000) * 10.0 ** rng.integers(-30, 30, 20000)
    forms = {
        'repr': [repr(value) for value in values.tolist()],
        '%.17g': [f'{value:.17g}' for value in values.tolist()],
        '%.16e': [f'{value:.16e}' for value in values.tolist()],
        '%.6f': [f'{value:.6f}' for value in (values / 10.0 ** rng.integers(-3, 25, 20000))],
        '1-18 digits': _random_decimals(rng, 20000, 18, 285),
        '1-30 digits': _random_decimals(rng, 3000, 30, 270),
        'midpoints': _near_midpoints(values[:2000].tolist()),
        'edges': ['9007199254740993', '1e22', '1e23', '5e-324', '2.2250738585072011e-308',
                  '1.7976931348623157e308', '-0', '0.0e10', '.5', '5.', '-00001.50', '1E+05',
                  '123456789012345678901234567890', '0.000000000000000000000000000001',
                  '999999999999999999', '9999999999999999999', '0.99999999999999999',
                  '0.000000000000000012345678901234567', '0.00000000000000001e-240',
                  '000000000000000001e-300', '+1.5', '-.5e-3', '1e-250', '1e250'],
    }
    for form, texts in forms.items():
        expected = np.array([float(text) for text in texts])
        read = _read_column(tmp_path / 'numbers.csv', texts)
        assert read.tobytes() == expected.tobytes(), form


@pytest.mark.parametrize('final', [True, False], ids=['final line feed', 'none'])
@pytest.mark.parametrize('ending', ['\n', '\r\n'], ids=['LF', 'CR LF'])
def test_csv_read_in_parts_equals_float_of_every_field(tmp_path, monkeypatch, ending, final):
    # Large bodies are parsed in parts on threads, each part writing its own rows: empty lines
    # in any part, CR LF line ends, a last line without its line feed, a column not read and
    # fields left to float() (near midpoints, 30 digits) give the arrays of float() of every
    # field, whatever the number of parts.
    from inverse_dynamics.offline import csv_files
    rng = np.random.default_rng(23)
    values = rng.standard_normal(4000) * 10.0 ** rng.integers(-30, 30, 4000)
    texts = [repr(value) for value in values.tolist()]
    texts[::7] = _near_midpoints(values[::14].tolist())[:len(texts[::7])]
    texts[3::11] = [f'{value:.30e}' for value in values[3::11].tolist()]
    lines = [f'{row},{text},x{row},{text},{-float(text)!r}' for row, text in enumerate(texts)]
    for row in (5, 1333, 2000, 2001):
        lines[row] += ending  # an empty line after it
    body = ending.join(lines) + (ending if final else '')
    path = tmp_path / 'parts.csv'
    path.write_bytes(('time,position.shoulder,note,position.elbow,position.wrist' + ending
                      + body).encode())
    expected = np.array([[float(text), float(text), -float(text)] for text in texts])
    monkeypatch.setattr(np, 'loadtxt', None)  # the fast path reads the columns it needs only
    monkeypatch.setattr(csv_files, '_PARALLEL_BYTES', 0)
    for cores in (1, 2, 3, 8):
        monkeypatch.setattr(csv_files, 'available_cores', lambda cores=cores: cores)
        read = read_recording(path, JOINTS)
        assert read.position.tobytes() == expected.tobytes(), cores
        np.testing.assert_array_equal(read.time, np.arange(len(texts)))
        assert read.position.flags.c_contiguous and not read.position.flags.writeable


def test_csv_numbers_numpy_accepts_take_the_slow_path(tmp_path, monkeypatch):
    calls = []
    loadtxt = np.loadtxt

    def spy(*args, **kwargs):
        calls.append(1)
        return loadtxt(*args, **kwargs)
    monkeypatch.setattr(np, 'loadtxt', spy)
    path = tmp_path / 'spaced.csv'
    path.write_text('time , position.q\n 0 , 1.5 \n1,\t-2.25e1\n')
    np.testing.assert_array_equal(read_recording(path, ['q']).position[:, 0], [1.5, -22.5])
    assert calls == [1]


def _repr_rows(time, columns):
    return ''.join(','.join(repr(float(value)) for value in row) + '\n'
                   for row in zip(time, *columns.values()))


def test_write_csv_writes_reprs_digits(tmp_path, monkeypatch):
    from inverse_dynamics.offline import csv_files
    results = []
    format_rows = csv_files._format_rows

    def spy(*args):
        results.append(format_rows(*args))
        return results[-1]
    monkeypatch.setattr(csv_files, '_format_rows', spy)
    rng = np.random.default_rng(12)
    samples = 3000
    # (Up to 2^50 and 10^15: larger ones are often integers with exact ties at 17 digits, as
    # are 2^-25..2^-22; those are tried below.)
    powers = 2.0 ** rng.integers(-700, 50, samples)
    tens = 10.0 ** rng.integers(-240, 15, samples)
    columns = {
        'normal': rng.standard_normal(samples),
        'scaled': rng.standard_normal(samples) * 10.0 ** rng.integers(-12, 12, samples),
        'short': np.array([round(value, int(places)) for value, places in zip(
            rng.standard_normal(samples), rng.integers(0, 12, samples))]),
        'integers': rng.integers(-10 ** 6, 10 ** 6, samples).astype(float),
        'eighths': rng.integers(8 * 10 ** 15, 9 * 10 ** 15, samples) / 8.0,  # 17-digit ties
        'powers_of_two': np.where(np.abs(np.log2(powers) + 23.5) < 2, 0.5, powers),
        'below_powers_of_two': np.nextafter(powers, 0.0),
        'above_powers_of_two': np.nextafter(powers, np.inf),
        'near_powers_of_ten': np.nextafter(tens, np.where(rng.random(samples) < 0.5, 0, np.inf)),
        'special': np.resize([0.0, -0.0, np.nan, np.inf, -np.inf, 1e16, 1e-5, 0.0001, 123.0,
                              1e15 + 0.5, 0.1, 5e-250], samples),
    }
    time = np.cumsum(rng.uniform(1e-3, 2e-3, samples))
    path = tmp_path / 'reprs.csv'
    write_csv(path, time, columns)
    assert results and all(length >= 0 for length in results)  # the fast path wrote it all
    assert path.read_text() == 'time,' + ','.join(columns) + '\n' + _repr_rows(time, columns)
    # Values it cannot decide (exact ties, beyond 1e250) hand their block to repr itself.
    results.clear()
    hard = {'hard': np.array([2.0 ** -25, 1e23, 2.0 ** 60 + 2 ** 8, 1e300, 5e-324])}
    write_csv(path, np.arange(5.0), hard)
    assert results == [-1]
    assert path.read_text() == 'time,hard\n' + _repr_rows(np.arange(5.0), hard)


# --- The differentiator ---------------------------------------------------------------------

AMPLITUDES = np.array([0.8, 0.3, 0.05])
FREQUENCIES = np.array([0.7, 2.3, 5.1]) * 2 * math.pi  # [rad/s]
PHASES = np.array([0.3, 1.1, 2.0])


def _sines(time, order=0):
    """Return the ``order``-th derivative of sum a sin(w t + phi) [rad / s^order]."""
    angle = FREQUENCIES * time[:, None] + PHASES + order * math.pi / 2
    return (AMPLITUDES * FREQUENCIES ** order * np.sin(angle)).sum(axis=1)


def _sine_derivative_bound(order):
    """Return M >= |d^order y / dt^order| of :func:`_sines` everywhere."""
    return float((AMPLITUDES * FREQUENCIES ** order).sum())


def _jittered_time(samples, step=2e-3, jitter=0.3, seed=4):
    rng = np.random.default_rng(seed)
    return 10.0 + np.cumsum(step * (1 + rng.uniform(-jitter, jitter, samples)))


def _reference_weights(time, half_window, degree):
    """Return the least-squares slope weights window by window (a slow, independent way)."""
    samples = len(time)
    width = 2 * half_window + 1
    weights = np.empty((samples, width))
    windows = np.empty((samples, width), dtype=int)
    for row in range(samples):
        start = min(max(row - half_window, 0), samples - width)
        windows[row] = np.arange(start, start + width)
        offsets = time[windows[row]] - time[row]
        scale = np.abs(offsets).max()
        # Row 1 of the pseudo-inverse maps the samples to the fitted slope at the centre.
        weights[row] = np.linalg.pinv(np.vander(offsets / scale, degree + 1,
                                                increasing=True))[1] / scale
    return weights, windows


def _truncation(time, weights, windows, degree=3):
    """Return sum_j |w_ij| |t_j - t_i|^(degree+1) / (degree+1)! [s^degree]."""
    return ((np.abs(weights) * np.abs(time[windows] - time[:, None]) ** (degree + 1)).sum(axis=1)
            / math.factorial(degree + 1))


@pytest.mark.parametrize('half_window, degree', [(4, 3), (2, 2), (3, 1), (6, 5)])
def test_derivative_is_exact_for_polynomials_up_to_its_degree(half_window, degree):
    time = _jittered_time(60)
    rng = np.random.default_rng(degree)
    centred = time - time.mean()
    coefficients = rng.standard_normal((degree + 1, 2))
    values = np.stack([np.polynomial.polynomial.polyval(centred, c) for c in coefficients.T], 1)
    slopes = np.stack([np.polynomial.polynomial.polyval(
        centred, np.polynomial.polynomial.polyder(c)) for c in coefficients.T], 1)
    np.testing.assert_allclose(derivative(time, values, half_window, degree), slopes,
                               rtol=0, atol=1e-9 * np.abs(slopes).max())
    # One degree more is not exact on jittered stamps: the degree really is the fit's.
    higher = centred ** (degree + 1)
    error = derivative(time, higher, half_window, degree) - (degree + 1) * centred ** degree
    assert np.abs(error).max() > 1e-6 * np.abs(higher).max()


ROUNDING = 1e-8  # [rad/s] eps times sum_j |w_ij| |y_j| (about 500 / s * 9 * 1 rad), with room


def test_derivative_of_sines_within_the_truncation_bound():
    # The fit is exact for cubics, so with y = P3 + R and |R(t_j)| <= M4 |t_j - t_i|^4 / 4!,
    # the error at sample i is sum_j w_ij R(t_j), at most M4 sum_j |w_ij| |t_j - t_i|^4 / 4!.
    time = _jittered_time(1500)
    position = _sines(time)
    weights, windows = _reference_weights(time, 4, 3)
    bound = _sine_derivative_bound(4) * _truncation(time, weights, windows)
    velocity = derivative(time, position)
    np.testing.assert_allclose(velocity, (weights * position[windows]).sum(axis=1),
                               rtol=0, atol=ROUNDING)
    error = np.abs(velocity - _sines(time, 1))
    assert np.all(error <= bound + ROUNDING)
    exact = np.abs(_sines(time, 1)).max()
    assert bound[4:-4].max() < 5e-4 * exact and bound.max() < 1e-2 * exact  # worth having
    np.testing.assert_allclose(derivative_error_bound(time, _sine_derivative_bound(4)), bound,
                               rtol=1e-9)


def test_completed_rates_within_their_bounds(tmp_path):
    # v_hat = v + e with |e| <= M4 T (T: the truncation sums above), and a_hat = D v_hat =
    # D v + D e, so |a_hat - a| <= M5 T_i + sum_j |w_ij| M4 T_j.
    time = _jittered_time(1500, seed=5)
    gains = np.array([1.0, -2.0])
    path = tmp_path / 'sines.csv'
    write_csv(path, time, {'position.a': gains[0] * _sines(time),
                           'position.b': gains[1] * _sines(time)})
    completed = complete(read_recording(path, ['a', 'b']))
    weights, windows = _reference_weights(time, 4, 3)
    truncation = _truncation(time, weights, windows)
    velocity_bound = _sine_derivative_bound(4) * truncation + ROUNDING
    acceleration_bound = (_sine_derivative_bound(5) * truncation
                          + (np.abs(weights) * velocity_bound[windows]).sum(axis=1) + 1e-6)
    magnitude = np.abs(gains)
    velocity_error = np.abs(completed.velocity - np.outer(_sines(time, 1), gains))
    acceleration_error = np.abs(completed.acceleration - np.outer(_sines(time, 2), gains))
    assert np.all(velocity_error <= np.outer(velocity_bound, magnitude))
    assert np.all(acceleration_error <= np.outer(acceleration_bound, magnitude))
    assert acceleration_bound[8:-8].max() < 0.01 * np.abs(_sines(time, 2)).max()
    assert completed.notes == (
        'velocity derived from position by a zero-phase local degree-3 least-squares fit over '
        '9 samples (Savitzky-Golay)',
        'acceleration derived from derived velocity by a zero-phase local degree-3 '
        'least-squares fit over 9 samples (Savitzky-Golay)')


def _lag(estimate, exact, rate):
    """Return the delay d [s] that best explains estimate(t) = exact(t - d), linearised."""
    inside = slice(20, -20)
    return float(-((estimate - exact)[inside] @ rate[inside]) / (rate[inside] @ rate[inside]))


def test_derivative_has_no_lag():
    time = _jittered_time(3000, seed=6)
    position = _sines(time)
    velocity, acceleration = _sines(time, 1), _sines(time, 2)
    step = float(np.diff(time).mean())
    lag = _lag(derivative(time, position), velocity, acceleration)
    assert abs(lag) < 1e-3 * step
    # The estimator sees the lag of a causal (backward) difference, about half a step.
    backward = np.concatenate([[0.0], np.diff(position) / np.diff(time)])
    assert _lag(backward, velocity, acceleration) == pytest.approx(step / 2, rel=0.1)
    # Zero phase: running time backwards mirrors the result exactly (up to rounding).
    mirrored = derivative(-time[::-1], position[::-1])[::-1]
    np.testing.assert_allclose(mirrored, -derivative(time, position), rtol=0, atol=1e-9)


def test_complete_keeps_recorded_rates(tmp_path):
    time = _jittered_time(40)
    path = tmp_path / 'with_velocity.csv'
    write_csv(path, time, {**{f'position.{joint}': _sines(time) for joint in JOINTS},
                           **{f'velocity.{joint}': _sines(time, 1) for joint in JOINTS}})
    recording = read_recording(path, JOINTS)
    completed = complete(recording)
    assert completed.velocity is recording.velocity
    np.testing.assert_array_equal(completed.acceleration, derivative(time, recording.velocity))
    assert completed.notes == (
        'acceleration derived from recorded velocity by a zero-phase local degree-3 '
        'least-squares fit over 9 samples (Savitzky-Golay)',)
    assert complete(completed) is completed


def test_too_short_for_the_window(tmp_path):
    time = _jittered_time(8)
    with pytest.raises(ValueError, match='8 samples, fewer than the window of 9'):
        derivative(time, _sines(time))
    path = tmp_path / 'short.csv'
    write_csv(path, time, {f'position.{joint}': _sines(time) for joint in JOINTS})
    with pytest.raises(ConfigError, match=re.escape(
            f'{path}: 8 samples, too few to derive rates (the differentiator needs at least '
            '9)')):
        complete(read_recording(path, JOINTS))


# --- Bad inputs: one case per error, each with its message ------------------------------------

HEADER = 'time,position.shoulder,position.elbow,position.wrist'


def _csv(text):
    def make(tmp_path):
        path = tmp_path / 'bad.csv'
        path.write_text(textwrap.dedent(text).lstrip('\n'))
        return path
    return make


def _bytes(name, content):
    def make(tmp_path):
        path = tmp_path / name
        path.write_bytes(content)
        return path
    return make


def _bag(messages=None, topics=None, storage='mcap'):
    """Return a maker of a bag of JointStates (stamp, names, position[, velocity])."""
    def make(tmp_path):
        typestore = _typestore()
        content = topics(typestore) if topics else {'/joint_states': (JOINT_STATE, [
            (int(T0_NS) + number, _joint_state(typestore, stamp, *fields))
            for number, (stamp, *fields) in enumerate(messages)])}
        return write_bag(tmp_path / 'bad_bag', storage, content)
    return make


def _corrupted(storage, cut):
    def make(tmp_path):
        bag = _bag(messages=[(T0_NS + number, JOINTS, [0.0, 0.0, 0.0]) for number in range(50)],
                   storage=storage)(tmp_path)
        (storage_file,) = [entry for entry in bag.iterdir() if entry.name != 'metadata.yaml']
        content = storage_file.read_bytes()
        storage_file.write_bytes(cut(content))
        return bag
    return make


def _missing(tmp_path):
    return tmp_path / 'nowhere.csv'


def _directory(tmp_path):
    (tmp_path / 'just_a_directory').mkdir()
    return tmp_path / 'just_a_directory'


def _bad_metadata(tmp_path):
    bag = _bag(messages=[(T0_NS, JOINTS, [0.0] * 3), (T0_NS + 1, JOINTS, [0.0] * 3)])(tmp_path)
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: {version: [')
    return bag


def _other_types(typestore):
    string = typestore.types['std_msgs/msg/String']
    return {'/joint_states': ('std_msgs/msg/String', [(int(T0_NS), string(data='q'))]),
            '/rosout_text': ('std_msgs/msg/String', [(int(T0_NS), string(data='r'))])}


def _no_messages(typestore):
    string = typestore.types['std_msgs/msg/String']
    return {'/joint_states': (JOINT_STATE, []),
            '/chatter': ('std_msgs/msg/String', [(int(T0_NS), string(data='x'))])}


S1, S2, S3 = T0_NS, T0_NS + 1_000_000, T0_NS + 2_000_000
Q = [0.1, 0.2, 0.3]

BAD_INPUTS = [
    # (what, make(tmp_path) -> path, expected message after '<path>: ')
    ('missing file', _missing, 'no such file or directory'),
    ('binary file', _bytes('data.bin', bytes(range(256)) * 4),
     r'neither a CSV file nor a ROS 2 bag \(not text, and no SQLite or MCAP magic bytes\)'),
    ('directory without metadata', _directory,
     r'a directory without metadata.yaml, so not a ROS 2 bag \(expected a CSV file or a ROS 2 '
     r'bag\)'),
    ('ROS 1 bag', _bytes('old.bag', b'#ROSBAG V2.0\n' + bytes(100)),
     r'a ROS 1 bag, not supported \(convert it to a ROS 2 bag: rosbags-convert --src '),
    ('only comments', _csv('# nothing\n# here\n'), r'no CSV header row \(expected a line'),
    ('no time column', _csv('t,position.shoulder,position.elbow,position.wrist\n0,1,2,3\n'),
     r'no time column in the header \(line 1\); found: t, position.shoulder, position.elbow, '
     'position.wrist'),
    ('missing position column', _csv('time,position.shoulder,position.wrist,velocity.elbow\n'
                                     '0,1,2,3\n'),
     r'no position.elbow column \(every model joint needs one\); found: time, '
     'position.shoulder, position.wrist, velocity.elbow'),
    ('partial velocity', _csv(f'{HEADER},velocity.elbow\n0,1,2,3,4\n1,1,2,3,4\n'),
     r'velocity columns for some joints only: has velocity.elbow, lacks velocity.shoulder, '
     r'velocity.wrist \(give all or none\)'),
    ('partial acceleration', _csv(f'{HEADER},acceleration.shoulder,acceleration.wrist\n'
                                  '0,1,2,3,4,5\n'),
     'acceleration columns for some joints only: has acceleration.shoulder, '
     'acceleration.wrist, lacks acceleration.elbow'),
    ('partial effort', _csv(f'{HEADER},effort.wrist\n0,1,2,3,4\n'),
     'effort columns for some joints only: has effort.wrist, lacks effort.shoulder, '
     'effort.elbow'),
    ('duplicate column', _csv(f'{HEADER},time\n0,1,2,3,0\n'),
     "line 1: column 'time' appears twice"),
    ('short row', _csv(f'# comment\n{HEADER}\n0,1,2,3\n\n1,1,2\n2,1,2,3\n'),
     r'line 5: 3 values, expected 4 \(one per header column\)'),
    ('long row', _csv(f'{HEADER}\n0,1,2,3\n1,1,2,3,4\n2,1,2,3\n'),
     r'line 3: 5 values, expected 4 \(one per header column\)'),
    ('not a number', _csv(f'{HEADER}\n0,1,2,3\n\n1,1,x2,3\n'),
     "line 4, column position.elbow: not a number: 'x2'"),
    ('empty field', _csv(f'{HEADER}\n0,1,2,3\n1,1,,3\n'),
     "line 3, column position.elbow: not a number: ''"),
    ('nan', _csv(f'{HEADER}\n0,1,2,3\n\n1,1,2,nan\n'),
     'line 4, column position.wrist: must be finite, got nan'),
    ('infinite time', _csv(f'{HEADER}\n0,1,2,3\ninf,1,2,3\n'),
     'line 3, column time: must be finite, got inf'),
    ('time repeats', _csv(f'{HEADER}\n0,1,2,3\n0.5,1,2,3\n\n0.5,1,2,3\n'),
     r'time must increase strictly, but line 5 \(time 0.5\) comes after line 3 \(time 0.5\)'),
    ('time goes back', _csv(f'{HEADER}\n0,1,2,3\n0.5,1,2,3\n0.25,1,2,3\n'),
     r'time must increase strictly, but line 4 \(time 0.25\) comes after line 3 \(time 0.5\)'),
    ('one sample', _csv(f'{HEADER}\n0,1,2,3\n'), '1 sample; a recording needs at least 2'),
    ('no samples', _csv(f'{HEADER}\n'), '0 samples; a recording needs at least 2'),
    ('truncated mcap', _corrupted('mcap', lambda content: content[:len(content) // 2]),
     'cannot read the bag: '),
    ('damaged sqlite3', _corrupted('sqlite3', lambda content: content[:100] + bytes(4000)),
     'cannot read the bag: '),
    ('bad metadata.yaml', _bad_metadata, 'cannot read the bag: Could not load YAML'),
    ('topic absent', _bag(topics=lambda typestore: {'/arm/joint_states': (JOINT_STATE, [
        (int(T0_NS), _joint_state(typestore, T0_NS, JOINTS, Q))]), '/chatter': (
        'std_msgs/msg/String', [(int(T0_NS), typestore.types['std_msgs/msg/String'](data='x'))])}),
     r'no topic /joint_states in the bag; topics: /arm/joint_states \[sensor_msgs/msg/'
     r'JointState\], /chatter \[std_msgs/msg/String\]'),
    ('topic of another type', _bag(topics=_other_types),
     'topic /joint_states has type std_msgs/msg/String, expected sensor_msgs/msg/JointState'),
    ('no messages', _bag(topics=_no_messages),
     'no sensor_msgs/msg/JointState messages with the model joints on /joint_states'),
    ('only other joints', _bag(messages=[(S1, ['gripper'], [0.0]), (S2, ['gripper'], [0.0])]),
     'no sensor_msgs/msg/JointState messages with the model joints on /joint_states; 2 name '
     r'none of the model joints \(shoulder, elbow, wrist\)'),
    ('message lacks a joint', _bag(messages=[(S1, JOINTS, Q), (S2, ['wrist', 'shoulder'],
                                                               [0.1, 0.2])]),
     r'/joint_states message 1 \(stamp 1700000000.124456789 s\): lacks joint elbow \(names: '
     r'wrist, shoulder\)'),
    ('joint named twice', _bag(messages=[(S1, JOINTS + ('elbow',), Q + [0.4])]),
     r'/joint_states message 0 \(stamp 1700000000.123456789 s\): names joint elbow twice'),
    ('short position array',
     _bag(messages=[(S1, JOINTS, Q), (S2, JOINTS, Q), (S3, JOINTS, Q[:2])]),
     r'/joint_states message 2 \(stamp 1700000000.125456789 s\): has 2 position values for 3 '
     'names'),
    ('long velocity array', _bag(messages=[(S1, JOINTS, Q, Q + [1.0])]),
     r'/joint_states message 0 \(stamp 1700000000.123456789 s\): has 4 velocity values for 3 '
     'names'),
    ('stamps go back', _bag(messages=[(S1, JOINTS, Q), (S3, JOINTS, Q), (S2, JOINTS, Q)]),
     r'time must increase strictly, but message 2 \(stamp 1700000000.124456789 s\) comes after '
     r'message 1 \(stamp 1700000000.125456789 s\)'),
    ('one message', _bag(messages=[(S1, JOINTS, Q)]),
     '1 /joint_states message with the model joints; a recording needs at least 2'),
]


@pytest.mark.parametrize('make, message', [case[1:] for case in BAD_INPUTS],
                         ids=[case[0] for case in BAD_INPUTS])
@pytest.mark.parametrize('other_paths', [False, True],
                         ids=['as usual', 'CSV mapped, bag deserialized'])
def test_bad_input_is_rejected_with_its_message(tmp_path, monkeypatch, make, message,
                                                other_paths):
    # Large CSV files are mapped rather than read, and parsed in parts; bags that the compiled
    # CDR pass does not take are deserialized by rosbags: the same messages either way.
    if other_paths:
        from inverse_dynamics.offline import csv_files
        monkeypatch.setattr(csv_files, '_PARALLEL_BYTES', 0)
        _bag_reader(monkeypatch, 'deserializer')
    path = make(tmp_path)
    with pytest.raises(ConfigError) as raised:
        read_recording(path, JOINTS)
    text = str(raised.value)
    assert '\n' not in text
    assert text.startswith(f'{path}: ')
    assert re.match(message, text[len(f'{path}: '):]), text


# --- Atomic writes ------------------------------------------------------------------------------

def _columns(samples):
    rng = np.random.default_rng(7)
    return {f'position.{joint}': rng.standard_normal(samples) for joint in JOINTS}


def test_write_into_missing_directory_names_the_full_path(tmp_path):
    target = tmp_path / 'missing' / 'out.csv'
    missing = re.escape(str(tmp_path / 'missing'))
    with pytest.raises(ConfigError, match=rf'^{re.escape(str(target))}: cannot write: the '
                                          rf'directory {missing} does not exist$'):
        write_csv(target, np.arange(3.0), _columns(3))
    with pytest.raises(ConfigError, match=rf'^{re.escape(str(tmp_path / "missing" / "bag"))}: '
                                          rf'cannot write: the directory {missing} does not '
                                          'exist$'):
        write_joint_state_bag(tmp_path / 'missing' / 'bag', np.arange(3), JOINTS,
                              np.zeros((3, 3)), None, None)
    assert list(tmp_path.iterdir()) == []


def test_write_csv_over_a_directory_leaves_no_temporary(tmp_path):
    (tmp_path / 'taken').mkdir()
    with pytest.raises(ConfigError, match=rf'^{re.escape(str(tmp_path / "taken"))}: cannot '
                                          'write: it is a directory$'):
        write_csv(tmp_path / 'taken', np.arange(3.0), _columns(3))
    assert [entry.name for entry in tmp_path.iterdir()] == ['taken']


def test_write_csv_relative_path_is_reported_in_full(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match=rf'^{re.escape(str(tmp_path / "no" / "x.csv"))}: '
                                          'cannot write'):
        write_csv(os.path.join('no', 'x.csv'), np.arange(3.0), _columns(3))


def test_existing_bag_is_not_replaced(tmp_path):
    (tmp_path / 'bag').mkdir()
    (tmp_path / 'bag' / 'keep.txt').write_text('mine')
    with pytest.raises(ConfigError, match=rf'^{re.escape(str(tmp_path / "bag"))}: cannot '
                                          'write: it exists already; choose a new name'):
        write_joint_state_bag(tmp_path / 'bag', np.arange(3), JOINTS, np.zeros((3, 3)),
                              None, None)
    assert (tmp_path / 'bag' / 'keep.txt').read_text() == 'mine'
    assert [entry.name for entry in tmp_path.iterdir()] == ['bag']


FAILING_WRITE = """
import os, resource, signal, sys
import numpy as np
from inverse_dynamics import ConfigError
from inverse_dynamics.offline.bags import write_joint_state_bag
from inverse_dynamics.offline.csv_files import write_csv
# Writes beyond 64 KiB fail with EFBIG, as on a full disk, partway through the file.
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 16, 1 << 16))
directory = sys.argv[1]
samples = 20000
rng = np.random.default_rng(0)
values = rng.standard_normal((samples, 3))
for what, write in [
        ('csv', lambda: write_csv(os.path.join(directory, 'out.csv'), np.arange(samples * 1.0),
                                  {'position.a%d' % k: values[:, k] for k in range(3)})),
        ('bag', lambda: write_joint_state_bag(os.path.join(directory, 'out_bag'),
                                              np.arange(samples) + 10**18, ['a', 'b', 'c'],
                                              values, values, values))]:
    try:
        write()
    except ConfigError as error:
        print(what, error)
    else:
        print(what, 'written')
"""


def test_failing_write_leaves_the_old_file_and_no_temporary(tmp_path):
    (tmp_path / 'out.csv').write_text('old\n')
    result = subprocess.run([sys.executable, '-c', FAILING_WRITE, str(tmp_path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    csv_line, bag_line = result.stdout.splitlines()
    assert csv_line == f'csv {tmp_path / "out.csv"}: cannot write: File too large'
    assert bag_line.startswith(f'bag {tmp_path / "out_bag"}: cannot write')
    assert sorted(entry.name for entry in tmp_path.iterdir()) == ['out.csv']
    assert (tmp_path / 'out.csv').read_text() == 'old\n'


def test_write_csv_replaces_an_existing_file_with_normal_permissions(tmp_path):
    path = tmp_path / 'out.csv'
    path.write_text('old\n')
    os.chmod(path, 0o600)
    umask = os.umask(0o022)
    try:
        write_csv(path, np.arange(3.0), _columns(3))
    finally:
        os.umask(umask)
    assert path.read_text().startswith('time,position.shoulder')
    assert path.stat().st_mode & 0o777 == 0o644
    assert [entry.name for entry in tmp_path.iterdir()] == ['out.csv']


def test_write_csv_rejects_mismatched_columns(tmp_path):
    with pytest.raises(ValueError, match=r'column position.elbow: shape \(2,\), expected \(3,\)'):
        write_csv(tmp_path / 'x.csv', np.arange(3.0), {'position.shoulder': np.zeros(3),
                                                       'position.elbow': np.zeros(2)})
    with pytest.raises(ValueError, match='no commas, newlines'):
        write_csv(tmp_path / 'x.csv', np.arange(3.0), {'a,b': np.zeros(3)})
    with pytest.raises(ValueError, match="column name 'time'"):
        write_csv(tmp_path / 'x.csv', np.arange(3.0), {'time': np.zeros(3)})
    assert list(tmp_path.iterdir()) == []


def test_write_joint_state_bag_rejects_bad_arguments(tmp_path):
    good = {'stamps_ns': np.arange(3) + T0_NS, 'joint_names': JOINTS,
            'position': np.zeros((3, 3)), 'velocity': None, 'effort': None}
    for change, message in [
            ({'position': np.zeros((3, 2))}, r'position: shape \(3, 2\), expected \(3, 3\)'),
            ({'effort': np.zeros((2, 3))}, r'effort: shape \(2, 3\), expected \(3, 3\)'),
            ({'stamps_ns': np.arange(3) * 0.5}, 'stamps_ns must be a 1-D integer array'),
            ({'stamps_ns': np.arange(3) - 1}, r'stamps_ns must be in \[0, 2\^31 s\)'),
            ({'storage': 'rosbag1'}, "storage must be one of mcap, sqlite3, got 'rosbag1'")]:
        with pytest.raises(ValueError, match=message):
            write_joint_state_bag(tmp_path / 'bag', **{**good, **change})
    assert list(tmp_path.iterdir()) == []


WITHOUT_ROSBAGS = """
import sys
sys.modules['rosbags'] = None  # as if it were not installed: importing it raises ImportError
import numpy as np
from inverse_dynamics import ConfigError
from inverse_dynamics.offline.bags import write_joint_state_bag
from inverse_dynamics.offline.recording import read_recording
directory, bag = sys.argv[1], sys.argv[2]
path = directory + '/r.csv'
with open(path, 'w') as stream:
    stream.write('time,position.a\\n0,1\\n1,2\\n')
print(read_recording(path, ['a']).position.tolist())
for attempt in (lambda: read_recording(bag, ['a']),
                lambda: write_joint_state_bag(directory + '/out', [1, 2], ['a'], [[0.0], [1.0]],
                                              None, None)):
    try:
        attempt()
    except ConfigError as error:
        print(error)
"""


def test_without_rosbags_csv_works_and_bags_say_what_to_install(tmp_path):
    bag = _bag(messages=[(S1, JOINTS, Q), (S2, JOINTS, Q)])(tmp_path)
    result = subprocess.run([sys.executable, '-c', WITHOUT_ROSBAGS, str(tmp_path), str(bag)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    hint = ('reading and writing ROS 2 bags needs the Python package rosbags: pip install '
            'rosbags (or run make in the inverse_dynamics repository)')
    assert result.stdout.splitlines() == ['[[1.0], [2.0]]', hint, hint]
    assert not (tmp_path / 'out').exists()


def test_importing_the_module_loads_neither_rosbags_nor_ros():
    code = ('import sys, inverse_dynamics.offline.recording; '
            'print(sorted(name for name in ("rosbags", "rclpy") if name in sys.modules))')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'
