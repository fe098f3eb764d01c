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
Joint-state recordings for the offline tools: what they hold, how they are read and completed.

:func:`read_recording` returns a :class:`Recording` in the model's joint order (SI units,
REP 103: s, rad or m, rad/s or m/s, rad/s^2 or m/s^2, N m or N). The input is told apart by
what it is, not by its name: a directory with ``metadata.yaml`` or a file starting with
SQLite's or MCAP's magic bytes is a ROS 2 bag (:mod:`inverse_dynamics.offline.bags`), any
other text file is CSV (:mod:`inverse_dynamics.offline.csv_files`).

:func:`derivative` is a zero-phase (non-causal) Savitzky-Golay differentiator on non-uniform
stamps; :func:`complete` fills missing velocities and accelerations with it.

Reference: A. Savitzky, M. J. E. Golay, "Smoothing and differentiation of data by simplified
least squares procedures", Analytical Chemistry 36(8), 1964.
"""

from dataclasses import dataclass, replace
import math
import os
from typing import Optional, Sequence, Tuple

from inverse_dynamics.mathematics.model import ConfigError
from inverse_dynamics.offline.bags import read_bag
from inverse_dynamics.offline.csv_files import KINDS, read_csv_file
import numpy as np

SQLITE_MAGIC = b'SQLite format 3\x00'
MCAP_MAGIC = b'\x89MCAP0\r\n'
ROS1_MAGIC = b'#ROSBAG V2.0'
# Differentiator defaults: a cubic over 9 samples is exact for cubics on any stamps (quartics
# at the centre of a uniform window) and still averages the noise (gain 0.34/h, against
# 0.71/h for a central difference).
DEFAULT_HALF_WINDOW = 4
DEFAULT_DEGREE = 3
_CHUNK = 1 << 13  # samples per block of the differentiator: its arrays stay in cache


def _frozen(array) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class Recording:
    """
    A joint-state recording in model joint order; arrays are read-only.

    ``time`` [s], shape (samples,), strictly increasing: a CSV's ``time`` column as written, or
    for a bag the seconds since its first header stamp (so float64 keeps nanoseconds).
    ``position`` [rad | m], ``velocity`` [rad/s | m/s], ``acceleration`` [rad/s^2 | m/s^2] and
    ``effort`` [N m | N] have shape (samples, dof); the last three are None when the input did
    not have them. ``stamps_ns`` (int64): a bag's header stamps [ns], to be copied into output
    messages exactly; for a CSV, ``round(time * 1e9)``. ``notes`` say what was derived or
    skipped, for the tools to print in their output header.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: Optional[np.ndarray]
    acceleration: Optional[np.ndarray]
    effort: Optional[np.ndarray]
    joint_names: Tuple[str, ...]
    source: str
    stamps_ns: np.ndarray
    notes: Tuple[str, ...] = ()

    @property
    def samples(self) -> int:
        """Return the number of samples."""
        return len(self.time)

    @property
    def dof(self) -> int:
        """Return the number of joints."""
        return len(self.joint_names)


def _recording(time, arrays, joint_names, source, stamps_ns, notes=()) -> Recording:
    return Recording(
        time=_frozen(time),
        **{kind: None if arrays.get(kind) is None else _frozen(arrays[kind]) for kind in KINDS},
        joint_names=tuple(joint_names),
        source=source,
        stamps_ns=_frozen(np.asarray(stamps_ns, dtype=np.int64)),
        notes=tuple(notes),
    )


def read_recording(path, joint_names: Sequence[str], topic: str = '/joint_states') -> Recording:
    """
    Read a joint-state recording: a CSV file or a ROS 2 bag (directory, ``.mcap`` or ``.db3``).

    From a bag, every ``sensor_msgs/msg/JointState`` on ``topic`` is read by joint name (any
    order, other joints ignored) and timed by its header stamp; velocity and effort are kept
    when every message has them. Messages naming none of the model's joints (another publisher
    on the same topic, a gripper say) are skipped and counted in the notes; a message with only
    some of them, a joint named twice or arrays of the wrong length are errors naming the
    message's index and stamp. If every header stamp is zero (an unstamped publisher), the bag's
    receive times are used instead, and the notes say so.

    :param path: the CSV file, the bag directory or a single bag storage file.
    :param joint_names: the model's joints, in model order (``model.joint_names``).
    :param topic: for bags, the ``sensor_msgs/msg/JointState`` topic to read.
    :return: a :class:`Recording` without derived rates (see :func:`complete`).
    :raises ConfigError: one line naming the file and what is wrong with it.
    """
    name = os.fspath(path)
    joint_names = tuple(joint_names)
    kind = _input_kind(name)
    if kind == 'csv':
        time, arrays, stamps_ns, notes = read_csv_file(name, joint_names)
    else:
        time, arrays, stamps_ns, notes = read_bag(name, kind, joint_names, topic)
    return _recording(time, arrays, joint_names, name, stamps_ns, notes)


def _input_kind(name: str) -> str:
    if os.path.isdir(name):
        if not os.path.isfile(os.path.join(name, 'metadata.yaml')):
            raise ConfigError(f'{name}: a directory without metadata.yaml, so not a ROS 2 bag '
                              '(expected a CSV file or a ROS 2 bag)')
        return 'directory'
    try:
        with open(name, 'rb') as stream:
            head = stream.read(4096)
    except FileNotFoundError:
        raise ConfigError(f'{name}: no such file or directory') from None
    except OSError as error:
        raise ConfigError(f'{name}: cannot read: {error.strerror}') from error
    if head.startswith(SQLITE_MAGIC):
        return 'sqlite3'
    if head.startswith(MCAP_MAGIC):
        return 'mcap'
    if head.startswith(ROS1_MAGIC):
        raise ConfigError(f'{name}: a ROS 1 bag, not supported (convert it to a ROS 2 bag: '
                          f'rosbags-convert --src {name} --dst <directory>)')
    if b'\0' in head or not _is_text(head):
        raise ConfigError(f'{name}: neither a CSV file nor a ROS 2 bag (not text, and no SQLite '
                          'or MCAP magic bytes)')
    return 'csv'


def _is_text(head: bytes) -> bool:
    try:
        head.decode('utf-8')
    except UnicodeDecodeError as error:
        # A multi-byte character cut by the 4096-byte read is still text.
        return error.start >= len(head) - 3
    return True


# --- Derivatives ----------------------------------------------------------------------------

def _derivative_weights(time: np.ndarray, half_window: int, degree: int):
    """
    Yield blocks (first, weights, offsets) of the differentiator for rows first, first + 1, ...

    Row i's derivative is sum_k weights[k, i - first] y[start_i + k] with start_i =
    clip(i - half_window, 0, samples - width); offsets[k, i - first] = t[start_i + k] - t_i [s].
    Window position k runs along the first axis, so that every sum over it adds whole rows.
    """
    samples = len(time)
    width = 2 * half_window + 1
    for first in range(0, samples, _CHUNK):
        rows = np.arange(first, min(first + _CHUNK, samples))
        starts = np.clip(rows - half_window, 0, samples - width)
        offsets = time[np.arange(width)[:, None] + starts] - time[rows]
        scale = np.maximum(-offsets[0], offsets[-1])  # stamps increase: the ends are farthest
        scaled = offsets / scale  # in [-1, 1]: keeps the normal equations well conditioned
        powers = [np.ones_like(scaled)]
        for _ in range(2 * degree):
            powers.append(powers[-1] * scaled)
        sums = [power.sum(axis=0) for power in powers]
        # Normal equations G c = V^T y with the Hankel matrix G[a][b] = sum_k s_k^(a+b); the
        # slope at the centre is c[1] = x . V^T y with G x = e_1.
        solution = _solve_hankel(sums, degree + 1)
        weights = sum(solution[power] * powers[power] for power in range(degree + 1))
        yield first, weights / scale, offsets


def _solve_hankel(sums, size: int):
    """Solve G x = e_1 for a batch of SPD Hankel matrices G[a][b] = sums[a + b] (Cholesky)."""
    lower = [[None] * size for _ in range(size)]
    for column in range(size):
        diagonal = sums[2 * column] - sum(lower[column][k] ** 2 for k in range(column))
        lower[column][column] = np.sqrt(diagonal)
        for row in range(column + 1, size):
            lower[row][column] = (sums[row + column] - sum(
                lower[row][k] * lower[column][k] for k in range(column))) / lower[column][column]
    forward = []
    for row in range(size):
        right = 1.0 if row == 1 else 0.0
        forward.append((right - sum(lower[row][k] * forward[k] for k in range(row)))
                       / lower[row][row])
    solution = [None] * size
    for row in reversed(range(size)):
        solution[row] = (forward[row] - sum(lower[k][row] * solution[k]
                                            for k in range(row + 1, size))) / lower[row][row]
    return solution


def _check_derivative_arguments(time, samples, half_window, degree):
    if half_window < 1 or not 1 <= degree <= 2 * half_window:
        raise ValueError(f'need half_window >= 1 and 1 <= degree <= 2 half_window, got '
                         f'half_window={half_window}, degree={degree}')
    if time.ndim != 1 or time.shape[0] != samples:
        raise ValueError(f'time must have shape ({samples},), got {time.shape}')
    if samples < 2 * half_window + 1:
        raise ValueError(f'{samples} samples, fewer than the window of '
                         f'{2 * half_window + 1}')
    if not np.all(np.diff(time) > 0):
        raise ValueError('time must increase strictly')


def derivative(time, values, half_window: int = DEFAULT_HALF_WINDOW,
               degree: int = DEFAULT_DEGREE) -> np.ndarray:
    """
    Return d values / d time by a zero-phase local polynomial fit (Savitzky-Golay).

    At every sample, a polynomial of ``degree`` is fitted by least squares to the
    ``2 half_window + 1`` samples around it (their own, non-uniform stamps) and differentiated at
    that sample. The window is centred, so nothing lags; within ``half_window`` of either end it
    is the first or last ``2 half_window + 1`` samples instead (a one-sided fit, less smooth).

    Exact (to rounding) for polynomials up to ``degree`` on any stamps; for an odd degree also
    for ``degree + 1`` at the centre of a uniform window. For a smooth signal with
    ``|d^(p+1) y / dt^(p+1)| <= M`` (p = ``degree``), the error at sample i is at most
    ``M / (p+1)! sum_j |w_ij| |t_j - t_i|^(p+1)`` (w: the fit's weights; see
    :func:`derivative_error_bound`). On a uniform grid of step h with the defaults (p = 3,
    9 samples) that is 2.58 M h^3 inside and 87 M h^3 at the first and last sample (inside,
    where the fit is quartic-exact, the error is in fact O(h^4)). White noise of standard
    deviation s becomes 0.34 s / h inside and 1.07 s / h at the ends (a central difference:
    0.71 s / h).

    :param time: sample times [s], shape (samples,), strictly increasing.
    :param values: shape (samples,) or (samples, n), in any unit u.
    :param half_window: samples on each side of the centre (the window is 2 half_window + 1).
    :param degree: polynomial degree, 1 <= degree <= 2 half_window.
    :return: the derivative [u/s], shaped like ``values``.
    :raises ValueError: for fewer samples than the window, non-increasing time or bad sizes.
    """
    time = np.asarray(time, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    _check_derivative_arguments(time, values.shape[0] if values.ndim else 0, half_window,
                                degree)
    return _apply_weights(_derivative_weights(time, half_window, degree), values, half_window)


def _apply_weights(blocks, values: np.ndarray, half_window: int) -> np.ndarray:
    """Return the derivative of ``values`` from the weight blocks of _derivative_weights."""
    flat = values.reshape(len(values), -1)
    samples = len(flat)
    width = 2 * half_window + 1
    out = np.empty_like(flat)
    for first, weights, _ in blocks:
        stop = first + weights.shape[1]
        block = out[first:stop]
        if first >= half_window and stop <= samples - half_window:
            # Interior block: every window is the block shifted, so plain slices do.
            start = first - half_window
            block[:] = weights[0][:, None] * flat[start:stop - half_window]
            for place in range(1, width):
                block += weights[place][:, None] * flat[start + place:stop - half_window + place]
        else:
            starts = np.clip(np.arange(first, stop) - half_window, 0, samples - width)
            block[:] = np.einsum('kr,krn->rn', weights, flat[np.arange(width)[:, None] + starts])
    return out.reshape(values.shape)


def derivative_error_bound(time, bound: float, half_window: int = DEFAULT_HALF_WINDOW,
                           degree: int = DEFAULT_DEGREE) -> np.ndarray:
    """
    Return the worst-case truncation error of :func:`derivative` at every sample.

    :param time: sample times [s], as for :func:`derivative`.
    :param bound: M >= |d^(degree+1) y / dt^(degree+1)| over the recording [u/s^(degree+1)].
    :param half_window: as for :func:`derivative`.
    :param degree: as for :func:`derivative`.
    :return: M / (degree+1)! sum_j |w_ij| |t_j - t_i|^(degree+1) [u/s], shape (samples,);
        rounding of the values is not included.
    """
    time = np.asarray(time, dtype=np.float64)
    _check_derivative_arguments(time, len(time), half_window, degree)
    out = np.empty(len(time))
    for first, weights, offsets in _derivative_weights(time, half_window, degree):
        out[first:first + weights.shape[1]] = (np.abs(weights)
                                               * np.abs(offsets) ** (degree + 1)).sum(axis=0)
    return out * (bound / math.factorial(degree + 1))


def complete(recording: Recording, half_window: int = DEFAULT_HALF_WINDOW,
             degree: int = DEFAULT_DEGREE) -> Recording:
    """
    Return ``recording`` with velocity and acceleration filled in where it has none.

    Velocity is derived from positions, acceleration from velocities (recorded or derived), by
    :func:`derivative`; the notes say which were derived and how.

    :param recording: the recording.
    :param half_window: samples on each side of the differentiator's centre.
    :param degree: the differentiator's polynomial degree.
    :return: a new :class:`Recording` (the same one if nothing was missing).
    :raises ConfigError: if the recording is shorter than the differentiator's window.
    """
    if recording.velocity is not None and recording.acceleration is not None:
        return recording
    width = 2 * half_window + 1
    if recording.samples < width:
        raise ConfigError(f'{recording.source}: {recording.samples} samples, too few to derive '
                          f'rates (the differentiator needs at least {width})')
    method = (f'by a zero-phase local degree-{degree} least-squares fit over {width} samples '
              '(Savitzky-Golay)')
    notes = list(recording.notes)
    changes = {}
    _check_derivative_arguments(recording.time, recording.samples, half_window, degree)
    # The weights depend on the stamps only: computed once for both rates.
    blocks = [(first, weights, None) for first, weights, _ in
              _derivative_weights(recording.time, half_window, degree)]
    velocity = recording.velocity
    if velocity is None:
        velocity = _frozen(_apply_weights(blocks, recording.position, half_window))
        changes['velocity'] = velocity
        notes.append(f'velocity derived from position {method}')
    if recording.acceleration is None:
        source = 'derived velocity' if 'velocity' in changes else 'recorded velocity'
        changes['acceleration'] = _frozen(_apply_weights(blocks, velocity, half_window))
        notes.append(f'acceleration derived from {source} {method}')
    return replace(recording, notes=tuple(notes), **changes)
