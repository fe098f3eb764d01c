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
Joint-state recordings for the offline tools: CSV files and ROS 2 bags in, CSV and bags out.

:func:`read_recording` returns a :class:`Recording` in the model's joint order (SI units,
REP 103: s, rad or m, rad/s or m/s, rad/s^2 or m/s^2, N m or N). The input is told apart by
what it is, not by its name: a directory with ``metadata.yaml`` or a file starting with
SQLite's or MCAP's magic bytes is a ROS 2 bag, any other text file is CSV.

- CSV: one header row naming the columns (``#`` comment lines may precede it), ``time`` [s]
  and ``position.<joint>`` for every model joint, optionally ``velocity.<joint>``,
  ``acceleration.<joint>`` and ``effort.<joint>`` (for every joint or for none); other columns
  are ignored. Plain decimal numbers are read by compiled code that rounds as ``float()``
  does; any other file goes to ``np.loadtxt``, which also finds the line of any error.
- Bags: the ``sensor_msgs/msg/JointState`` messages on one topic, read by joint name, timed by
  their header stamps. Read with rosbags (pure Python, both storage formats, no ROS install),
  an optional dependency imported only when a bag is read or written. Its reader iterates the
  messages; their little-endian CDR is decoded by one compiled pass over all of them (100 000
  messages in 0.07 s, against 0.9 s for rosbags' deserializer), anything else by rosbags.

:func:`derivative` is a zero-phase (non-causal) Savitzky-Golay differentiator on non-uniform
stamps; :func:`complete` fills missing velocities and accelerations with it. The writers
(:func:`write_csv`, :func:`write_joint_state_bag`) are atomic: they write a temporary sibling
and rename it, so a failed write leaves nothing behind. CSV numbers are written as ``repr``
writes them (the shortest digits that read back bit for bit), by compiled code.

Reference: A. Savitzky, M. J. E. Golay, "Smoothing and differentiation of data by simplified
least squares procedures", Analytical Chemistry 36(8), 1964.
"""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from fractions import Fraction
from functools import lru_cache
import io
import math
import mmap
import os
from pathlib import Path
import re
import shutil
import struct
import tempfile
from typing import Dict, Optional, Sequence, Tuple
import uuid
import warnings

from inverse_dynamics.dynamics import register_kernels
from inverse_dynamics.model import ConfigError
from numba import njit
import numpy as np

KINDS = ('position', 'velocity', 'acceleration', 'effort')
JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
SQLITE_MAGIC = b'SQLite format 3\x00'
MCAP_MAGIC = b'\x89MCAP0\r\n'
ROS1_MAGIC = b'#ROSBAG V2.0'
BAG_STORAGES = ('mcap', 'sqlite3')
ROSBAGS_HINT = ('reading and writing ROS 2 bags needs the Python package rosbags: '
                'pip install rosbags (or run make in the inverse_dynamics repository)')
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
        return _read_csv(name, joint_names)
    return _read_bag(name, kind, joint_names, topic)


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


# --- CSV ------------------------------------------------------------------------------------

def _read_csv(name: str, joint_names: Tuple[str, ...]) -> Recording:
    try:
        with open(name, 'rb') as stream:
            content = _file_content(stream)
    except OSError as error:
        raise ConfigError(f'{name}: cannot read: {error.strerror}') from error
    try:
        return _csv_recording(name, content, joint_names)
    finally:
        if isinstance(content, mmap.mmap):
            try:
                content.close()
            except BufferError:  # a traceback still holds a view: the collector closes it
                pass


def _file_content(stream):
    """Return a regular file's bytes mapped (no copy: parsed where the page cache holds them)."""
    if stream.seekable() and os.fstat(stream.fileno()).st_size > _PARALLEL_BYTES:
        return mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ)
    return stream.read()


def _csv_recording(name: str, content, joint_names: Tuple[str, ...]) -> Recording:
    """Return the recording of a CSV file's ``content`` (bytes or a read-only mmap)."""
    header, header_line, body_start = _csv_header(name, content)
    columns = [column.strip() for column in header.split(',')]
    index = {}
    for number, column in enumerate(columns):
        if column in index:
            raise ConfigError(f'{name}: line {header_line}: column {column!r} appears twice')
        index[column] = number
    if 'time' not in index:
        raise ConfigError(f'{name}: no time column in the header (line {header_line}); found: '
                          f'{", ".join(columns)}')
    wanted = {'time': [index['time']]}
    for kind in KINDS:
        present = [joint for joint in joint_names if f'{kind}.{joint}' in index]
        missing = [joint for joint in joint_names if f'{kind}.{joint}' not in index]
        if kind == 'position' and missing:
            raise ConfigError(f'{name}: no position.{missing[0]} column (every model joint needs '
                              f'one); found: {", ".join(columns)}')
        if present and missing:
            raise ConfigError(
                f'{name}: {kind} columns for some joints only: has '
                f'{", ".join(f"{kind}.{joint}" for joint in present)}, lacks '
                f'{", ".join(f"{kind}.{joint}" for joint in missing)} (give all or none)')
        if present:
            wanted[kind] = [index[f'{kind}.{joint}'] for joint in joint_names]
    parsed = _parse_simple_csv(content, body_start, len(columns), wanted)
    if parsed is None:
        parsed = _load_csv(name, content[body_start:], header_line, columns, wanted)
    time, arrays = parsed
    bad = []  # the first non-finite value of each kind: (row, kind, place, value)
    for order, (kind, values) in enumerate((('time', time[:, None]), *arrays.items())):
        finite = np.isfinite(values)
        if not finite.all():
            row, place = np.argwhere(~finite)[0]
            bad.append((row, order, columns[wanted[kind][place]], float(values[row, place])))
    if bad:
        row, _, column, value = min(bad)
        line = _csv_line_numbers(content[body_start:], header_line)[row]
        raise ConfigError(f'{name}: line {line}, column {column}: must be finite, got {value!r}')
    rows = len(time)
    if rows < 2:
        raise ConfigError(f'{name}: {rows} sample{"" if rows == 1 else "s"}; a recording needs '
                          'at least 2')
    _check_increasing(name, time, lambda row: (
        f'line {_csv_line_numbers(content[body_start:], header_line)[row]} '
        f'(time {float(time[row])!r})'))
    return _recording(time, arrays, joint_names, name, np.round(time * 1e9))


def _load_csv(name, body, header_line, columns, wanted):
    """Return (time, {kind: array}) of ``body`` read by np.loadtxt, or raise its finding."""
    # Anything the fast parser does not take (nan, spaces, a bad row): numpy decides, and the
    # error messages come from its findings. It reads the last column as well, so that it
    # rejects rows shorter than the header; the comma count catches longer ones.
    order = [number for numbers in wanted.values() for number in numbers]
    usecols = sorted(set(order) | {len(columns) - 1})
    try:
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', UserWarning)  # 'input contained no data'
            table = np.loadtxt(io.BytesIO(body), delimiter=',', comments=None,
                               usecols=usecols, dtype=np.float64, ndmin=2, encoding='utf-8')
    except ValueError as error:
        raise _csv_parse_error(name, body, header_line, columns, error) from None
    if body.count(b',') != table.shape[0] * (len(columns) - 1):
        raise _csv_width_error(name, body, header_line, columns)
    arrays = {kind: np.ascontiguousarray(table[:, [usecols.index(number) for number in numbers]])
              for kind, numbers in wanted.items()}
    return np.ascontiguousarray(arrays.pop('time')[:, 0]), arrays


# Fast path of the CSV reader. np.loadtxt converts numbers with CPython's correctly rounded
# strtod, whose exact big-number path for 16-17 significant digits (full-precision exports)
# takes most of its time. This parser reads plain decimal numbers (sign, digits, point,
# exponent) and rounds them correctly without big numbers: Clinger's exact fast path, else
# the product w 10^q in double-double arithmetic (error below 2^-100), whose rounding is
# certain unless it lies within 2^-95 of a midpoint between two doubles; such rare fields, and
# numbers with more than 18 digits or beyond 1e+-250, are converted by Python's float(). Any
# other token or a row of the wrong length sends the whole file to np.loadtxt.

_DIGITS = 18  # significant digits kept exactly (< 2^63 for the integer arithmetic)
_POWER_RANGE = 300  # 10^q tabulated for |q| <= this
_EXPONENT_LIMIT = 250  # |decimal exponent| of the double-double path: no subnormal parts
_HARD_FIELDS = 4096  # fields for Python's float() before the file goes to np.loadtxt


@lru_cache(maxsize=1)
def _powers_of_ten():
    """Return 10^q, q = -300..300, as double-double (hi, lo) arrays, exact to 2^-106."""
    high = np.empty(2 * _POWER_RANGE + 1)
    low = np.empty(2 * _POWER_RANGE + 1)
    for place, exponent in enumerate(range(-_POWER_RANGE, _POWER_RANGE + 1)):
        exact = Fraction(10) ** exponent
        high[place] = float(exact)
        low[place] = float(exact - Fraction(high[place]))
    return high, low


@njit(inline='always')
def _two_product(a, b):
    """Return (p, e) with p = fl(a b) and p + e = a b exactly (Dekker, no FMA needed)."""
    product = a * b
    split = 134217729.0 * a
    a_high = split - (split - a)
    a_low = a - a_high
    split = 134217729.0 * b
    b_high = split - (split - b)
    b_low = b - b_high
    error = ((a_high * b_high - product) + a_high * b_low + a_low * b_high) + a_low * b_low
    return product, error


@njit(inline='always')
def _decimal_to_double(mantissa, exponent, digits, power_high, power_low):
    """Return (mantissa 10^exponent correctly rounded, True), or (0, False) if unsure."""
    if mantissa == 0:
        return 0.0, True
    if mantissa <= 9007199254740992 and -22 <= exponent <= 22:
        # Clinger: both operands exact, one rounding.
        if exponent >= 0:
            return float(mantissa) * power_high[_POWER_RANGE + exponent], True
        return float(mantissa) / power_high[_POWER_RANGE - exponent], True
    leading = exponent + digits - 1
    if leading < -_EXPONENT_LIMIT or leading > _EXPONENT_LIMIT:
        return 0.0, False
    high = float(mantissa)
    low = float(mantissa - np.int64(high))
    ten_high = power_high[_POWER_RANGE + exponent]
    ten_low = power_low[_POWER_RANGE + exponent]
    product, error = _two_product(high, ten_high)
    tail = error + (high * ten_low + low * ten_high)
    value = product + tail
    rest = tail - (value - product)  # exact (Fast2Sum), |rest| <= half the gap at value
    if rest == 0.0:
        return value, True
    if abs(rest) < value * 2.0 ** -55:
        return value, True  # far from a midpoint: either gap at value (> 0) is >= value 2^-53
    # The gap to the neighbour on rest's side: an ulp, or half of one below a power of two.
    fraction, power = math.frexp(value)
    gap = math.ldexp(1.0, power - 53)
    if fraction == 0.5 and rest < 0.0:
        gap *= 0.5
    if abs(abs(rest) - 0.5 * gap) <= value * 2.0 ** -95:
        return 0.0, False
    return value, True


@njit(inline='always')
def _parse_field(data, index, power_high, power_low):
    """Return (value, status, end) of the number at data[index:]: status 0 done, 1 for float()."""
    # The common field, at most 18 digits: one multiply-add per digit, no digit counting (about
    # a third faster); longer ones, such as those with many leading zeros, take the careful loop.
    size = len(data)
    field_start = index
    negative = False
    if index < size and (data[index] == 45 or data[index] == 43):  # '-', '+'
        negative = data[index] == 45
        index += 1
    digits_start = index
    mantissa = np.int64(0)
    # (The digit loops are written out: as a function returning (index, mantissa) they take
    # half as long again.)
    while index < size:
        digit = np.int64(data[index]) - 48
        if digit < 0 or digit > 9:
            break
        mantissa = mantissa * 10 + digit  # may wrap when digits > _DIGITS, then not used
        index += 1
    digits = index - digits_start
    exponent = 0
    if index < size and data[index] == 46:  # '.'
        index += 1
        point = index
        while index < size:
            digit = np.int64(data[index]) - 48
            if digit < 0 or digit > 9:
                break
            mantissa = mantissa * 10 + digit
            index += 1
        exponent = point - index
        digits += index - point
    if digits == 0 or digits > _DIGITS:
        return _parse_field_carefully(data, field_start, power_high, power_low)
    if index < size and (data[index] == 101 or data[index] == 69):  # 'e', 'E'
        index, power, valid = _exponent(data, index + 1, size)
        if not valid:
            return 0.0, 2, index
        exponent += power
    # digits counts leading zeros as well: _decimal_to_double's range check stays on the safe
    # side (10^exponent stays above 1e-268, where no double-double part is subnormal).
    value, certain = _decimal_to_double(mantissa, exponent, digits, power_high, power_low)
    if not certain:
        return 0.0, 1, index
    return -value if negative else value, 0, index


@njit(inline='always')
def _exponent(data, index, size):
    """Return (end, power, valid) of the exponent after an 'e' at data[index:]."""
    sign = 1
    if index < size and (data[index] == 45 or data[index] == 43):
        sign = -1 if data[index] == 45 else 1
        index += 1
    if index == size or not 48 <= data[index] <= 57:
        return index, 0, False
    power = 0
    while index < size and 48 <= data[index] <= 57:
        power = min(power * 10 + (data[index] - 48), 100000)
        index += 1
    return index, sign * power, True


@njit(cache=True, nogil=True)  # rare: not inlined, so that the common path stays lean
def _parse_field_carefully(data, index, power_high, power_low):
    """_parse_field for any number of digits: the first 18 significant ones exact, then zeros."""
    size = len(data)
    negative = False
    if index < size and (data[index] == 45 or data[index] == 43):  # '-', '+'
        negative = data[index] == 45
        index += 1
    mantissa = np.int64(0)
    digits = 0
    exponent = 0
    seen = False
    inexact = False
    while index < size and 48 <= data[index] <= 57:
        digit = data[index] - 48
        seen = True
        if digits < _DIGITS:
            if mantissa > 0 or digit > 0:
                mantissa = mantissa * 10 + digit
                digits += 1
        else:
            exponent += 1
            inexact = inexact or digit > 0
        index += 1
    if index < size and data[index] == 46:  # '.'
        index += 1
        while index < size and 48 <= data[index] <= 57:
            digit = data[index] - 48
            seen = True
            if digits < _DIGITS:
                if mantissa > 0 or digit > 0:
                    mantissa = mantissa * 10 + digit
                    digits += 1
                exponent -= 1
            else:
                inexact = inexact or digit > 0
            index += 1
    if not seen:
        return 0.0, 2, index
    if index < size and (data[index] == 101 or data[index] == 69):  # 'e', 'E'
        index, power, valid = _exponent(data, index + 1, size)
        if not valid:
            return 0.0, 2, index
        exponent += power
    if inexact:
        return 0.0, 1, index
    value, certain = _decimal_to_double(mantissa, exponent, digits, power_high, power_low)
    if not certain:
        return 0.0, 1, index
    return -value if negative else value, 0, index


@njit(cache=True, nogil=True)
def _count_lines(data, start, end):
    """Return the number of line feeds in data[start:end]."""
    part = data[start:end]
    count = 0
    for index in range(part.shape[0]):  # from 0: no negative-index check, so it vectorizes
        count += np.int64(part[index] == 10)
    return count


@njit(cache=True, nogil=True)
def _parse_rows(data, start, end, columns, base, stride, first_row, out, hard, power_high,
                power_low):
    """
    Parse the rows of data[start:end]; return (rows, hard fields), or (-1, 0) to give up.

    Column c of the part's row r goes to ``out[base[c] + (first_row + r) * stride[c]]``, or
    nowhere if ``base[c] < 0``; ``hard`` collects (place in ``out``, start, end) of the fields
    left to Python's float(). A part ends after a line feed or at the end of ``data``.
    """
    index = start
    row = 0
    hard_count = 0
    while index < end:
        if data[index] == 10:  # an empty line holds no row, as for np.loadtxt
            index += 1
            continue
        if data[index] == 13 and index + 1 < end and data[index + 1] == 10:
            index += 2
            continue
        column = 0
        while True:
            if column >= columns:
                return -1, 0
            start_of_field = index
            if base[column] >= 0:
                value, status, index = _parse_field(data, index, power_high, power_low)
                if status == 2:
                    return -1, 0
                field = base[column] + (first_row + row) * stride[column]
                if status == 1:
                    if hard_count == len(hard):
                        return -1, 0
                    hard[hard_count, 0] = field
                    hard[hard_count, 1] = start_of_field
                    hard[hard_count, 2] = index
                    hard_count += 1
                out[field] = value
            else:
                while index < end and data[index] != 44 and data[index] != 10:
                    index += 1
            column += 1
            # A field ends at a comma, at the end of the line (LF or CR LF) or of the data.
            if index < end and data[index] == 13:
                index += 1
                if index < end and data[index] != 10:
                    return -1, 0
            if index >= end or data[index] == 10:
                break
            if data[index] != 44:
                return -1, 0
            index += 1
        if column != columns:
            return -1, 0
        row += 1
        index += 1
    return row, hard_count


# Bodies of this size and more are parsed in parts, one per core: numba's kernels release the
# GIL, so threads suffice (a full-precision 6-joint plan is some 400 bytes per sample).
_PARALLEL_BYTES = 1 << 22


def available_cores() -> int:
    """Return the number of cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def map_in_threads(function, items, threads: int):
    """Yield ``function(item)`` in order, on up to ``threads`` threads (for nogil kernels)."""
    items = list(items)
    if threads <= 1 or len(items) <= 1:
        yield from map(function, items)
        return
    with ThreadPoolExecutor(min(threads, len(items))) as pool:
        yield from pool.map(function, items)


def _parts(content: bytes, start: int, count: int):
    """Split content[start:] into up to ``count`` (start, end) parts ending after a line feed."""
    size = len(content) - start
    bounds = [start]
    for part in range(1, count):
        at = content.find(b'\n', max(bounds[-1], start + size * part // count))
        if at < 0:
            break
        bounds.append(at + 1)
    bounds.append(len(content))
    return [(first, end) for first, end in zip(bounds, bounds[1:]) if end > first]


def _parse_simple_csv(content: bytes, body_start: int, columns: int, wanted: Dict[str, list]):
    """
    Return (time, {kind: array (samples, dof)}) of a plain numeric CSV body, or None.

    The body is content[body_start:], read in place; the arrays are views of one buffer, without
    copies. None leaves the body to np.loadtxt.
    """
    data = np.frombuffer(content, dtype=np.uint8)
    size = len(content) - body_start
    parts = _parts(content, body_start, available_cores() if size >= _PARALLEL_BYTES else 1)
    threads = len(parts)
    lines = list(map_in_threads(lambda part: _count_lines(data, *part), parts, threads))
    if not lines:
        lines = [0]
    elif content[-1:] != b'\n':
        lines[-1] += 1
    samples = sum(lines)
    kinds = [kind for kind in wanted if kind != 'time']
    dof = len(wanted['position'])
    out = np.empty(samples * (1 + dof * len(kinds)))
    base = np.full(columns, -1, dtype=np.int64)
    stride = np.ones(columns, dtype=np.int64)
    base[wanted['time'][0]] = 0
    for place, kind in enumerate(kinds):
        for joint, number in enumerate(wanted[kind]):
            base[number] = samples * (1 + place * dof) + joint
            stride[number] = dof
    first_rows = np.cumsum([0] + lines[:-1]).tolist()
    powers = _powers_of_ten()

    def parse(number):
        hard = np.empty((_HARD_FIELDS, 3), dtype=np.int64)
        rows, hard_count = _parse_rows(data, *parts[number], columns, base, stride,
                                       first_rows[number], out, hard, *powers)
        return rows, hard[:hard_count]

    results = list(map_in_threads(parse, range(len(parts)), threads))
    if any(rows < 0 for rows, _ in results):
        return None
    for _, hard in results:
        for place, start, end in hard.tolist():
            out[place] = float(content[start:end])
    time = out[:samples]
    arrays = {kind: out[samples * (1 + place * dof):samples * (1 + (place + 1) * dof)].reshape(
        samples, dof) for place, kind in enumerate(kinds)}
    if any(rows != count for (rows, _), count in zip(results, lines)):
        # Empty lines left rows unused at the end of some parts.
        keep = np.concatenate([np.arange(first, first + rows) for (rows, _), first
                               in zip(results, first_rows)])
        time = time[keep]
        arrays = {kind: values[keep] for kind, values in arrays.items()}
    return time, arrays


def _csv_header(name: str, content: bytes):
    """Return the header row, its line number (1-based) and the offset of the next line."""
    position = 3 if content[:3] == b'\xef\xbb\xbf' else 0  # spreadsheets' byte order mark
    line = 0
    while position < len(content):
        end = content.find(b'\n', position)
        end = len(content) if end < 0 else end + 1
        line += 1
        text = content[position:end].strip()
        position = end
        if text and not text.startswith(b'#'):
            try:
                return text.decode('utf-8'), line, position
            except UnicodeDecodeError:
                break
    raise ConfigError(f'{name}: no CSV header row (expected a line naming the columns: time, '
                      'position.<joint>, ...)')


def _csv_line_numbers(body: bytes, header_line: int) -> np.ndarray:
    """Return the file line number of every data row, the slow way (for error messages)."""
    return np.array([header_line + 1 + number for number, line in enumerate(body.split(b'\n'))
                     if line not in (b'', b'\r')], dtype=np.int64)


_NOT_A_NUMBER = re.compile(r'could not convert string (.*) to float64 at row (\d+), column (\d+)')
_TOO_SHORT = re.compile(r'invalid column index \d+ at row (\d+) with (\d+) columns')


def _csv_parse_error(name, body, header_line, columns, error) -> ConfigError:
    """Translate loadtxt's error (rows counted without blank lines) into file lines."""
    text = ' '.join(str(error).split())
    match = _NOT_A_NUMBER.search(text)
    if match:
        line = _csv_line_numbers(body, header_line)[int(match.group(2))]
        return ConfigError(f'{name}: line {line}, column {columns[int(match.group(3)) - 1]}: not '
                           f'a number: {match.group(1)}')
    match = _TOO_SHORT.search(text)
    if match:
        line = _csv_line_numbers(body, header_line)[int(match.group(1)) - 1]
        return ConfigError(f'{name}: line {line}: {match.group(2)} values, expected '
                           f'{len(columns)} (one per header column)')
    return ConfigError(f'{name}: not a numeric CSV table: {text}')


def _csv_width_error(name, body, header_line, columns) -> ConfigError:
    for number, line in enumerate(body.split(b'\n')):
        values = line.count(b',') + 1
        if line not in (b'', b'\r') and values != len(columns):
            return ConfigError(f'{name}: line {header_line + 1 + number}: {values} values, '
                               f'expected {len(columns)} (one per header column)')
    return ConfigError(f'{name}: rows of unequal length')


def _check_increasing(name: str, values: np.ndarray, describe) -> None:
    """Raise unless ``values`` increase strictly; ``describe(row)`` names a row."""
    bad = np.flatnonzero(~(np.diff(values) > 0))
    if bad.size:
        row = int(bad[0])
        raise ConfigError(f'{name}: time must increase strictly, but {describe(row + 1)} comes '
                          f'after {describe(row)}')


# --- ROS 2 bags -----------------------------------------------------------------------------

def _import_rosbags():
    """Return the rosbags modules used here, or raise ConfigError saying what to install."""
    try:
        from rosbags import highlevel, rosbag2, serde, typesys
    except ImportError as error:
        raise ConfigError(ROSBAGS_HINT) from error
    return highlevel, rosbag2, serde, typesys


def _bag_errors(rosbag2, serde, highlevel):
    """Return the exceptions by which rosbags reports an unreadable or corrupt bag."""
    return (highlevel.AnyReaderError, rosbag2.ReaderError, serde.SerdeError, OSError,
            ValueError, TypeError, KeyError, IndexError, EOFError, struct.error)


def _one_line(error) -> str:
    return ' '.join(str(error).split()) or type(error).__name__


def _read_bag(name: str, kind: str, joint_names: Tuple[str, ...], topic: str) -> Recording:
    highlevel, rosbag2, serde, typesys = _import_rosbags()
    typestore = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
    with tempfile.TemporaryDirectory(prefix='inverse_dynamics_bag_') as scratch:
        try:
            reader = highlevel.AnyReader([_rosbags_path(name, kind, scratch)],
                                         default_typestore=typestore)
            with reader:
                return _read_joint_states(name, reader, joint_names, topic)
        except ConfigError:
            raise
        except _bag_errors(rosbag2, serde, highlevel) as error:
            raise ConfigError(f'{name}: cannot read the bag: {_one_line(error)}') from error


def _rosbags_path(name: str, kind: str, scratch: str):
    """Return a path rosbags opens as ``kind``; it goes by the suffix, this module by content."""
    path = Path(name).absolute()
    suffix = {'mcap': '.mcap', 'sqlite3': '.db3'}.get(kind)
    if suffix is None or path.suffix == suffix:
        return path
    alias = Path(scratch) / ('recording' + suffix)
    os.symlink(path, alias)
    return alias


class _Layout:
    """Where the model's joints are in messages naming ``names`` (cached per name tuple)."""

    def __init__(self, names: Tuple[str, ...], joint_names: Tuple[str, ...]):
        self.width = len(names)
        where = {}
        self.problem = None
        for number, joint in enumerate(names):
            if joint in where and joint in joint_names:
                self.problem = f'names joint {joint} twice'
            where.setdefault(joint, number)
        missing = [joint for joint in joint_names if joint not in where]
        # Messages naming none of the model's joints come from another publisher on the same
        # topic (a gripper, say): they are skipped and counted. A message with only some of the
        # joints means the recording does not fit the model: that is an error.
        self.skip = len(missing) == len(joint_names)
        if missing and not self.skip and self.problem is None:
            self.problem = (f'lacks joint{"s" if len(missing) > 1 else ""} {", ".join(missing)}'
                            f' (names: {", ".join(names)})')
        self.columns = None if self.skip else np.array([where.get(joint, -1)
                                                        for joint in joint_names])


def _read_joint_states(name, reader, joint_names, topic) -> Recording:
    topics = reader.topics
    if topic not in topics:
        found = ', '.join(f'{other} [{info.msgtype}]' for other, info in sorted(topics.items()))
        raise ConfigError(f'{name}: no topic {topic} in the bag; topics: {found or "none"}')
    info = topics[topic]
    if info.msgtype != JOINT_STATE_TYPE:
        raise ConfigError(f'{name}: topic {topic} has type {info.msgtype}, expected '
                          f'{JOINT_STATE_TYPE}')
    raws, received_stamps = [], []
    for _, received, raw in reader.messages(connections=info.connections):
        raws.append(raw)
        received_stamps.append(received)
    # Little-endian CDR, which rosbag2 records on every common machine, is read in one compiled
    # pass over all messages; anything else (or anything the pass finds odd) goes through
    # rosbags' deserializer, whose errors are then the ones reported.
    fields = _cdr_joint_states(raws)
    if fields is None:
        fields = _deserialized_joint_states(raws, reader.typestore.deserialize_cdr)
    return _joint_state_recording(name, topic, joint_names, fields,
                                  np.array(received_stamps, dtype=np.int64))


@dataclass(frozen=True)
class _JointStates:
    """The fields of a topic's JointState messages as arrays, and their names on demand."""

    seconds: np.ndarray      # header stamps, per message
    nanoseconds: np.ndarray
    same_names: np.ndarray   # True where a message names what the one before it names
    counts: Dict[str, np.ndarray]   # per kind (position, velocity, effort): values per message
    starts: Dict[str, np.ndarray]   # per kind: where they start in ``values``
    values: np.ndarray
    names: object            # names(message) -> the message's names, a tuple of str


_KIND_NAMES = ('position', 'velocity', 'effort')


def _deserialized_joint_states(raws, deserialize) -> _JointStates:
    """Return the fields of the messages by rosbags' deserializer (any CDR it reads)."""
    messages = [deserialize(raw, JOINT_STATE_TYPE) for raw in raws]
    count = len(messages)
    names = [tuple(message.name) for message in messages]
    same = np.array([number > 0 and names[number] == names[number - 1]
                     for number in range(count)], dtype=bool)
    counts, starts, pieces, total = {}, {}, [], 0
    for kind in _KIND_NAMES:
        arrays = [np.asarray(getattr(message, kind), dtype=np.float64) for message in messages]
        counts[kind] = np.fromiter(map(len, arrays), np.int64, count)
        starts[kind] = total + np.cumsum(counts[kind]) - counts[kind]
        total += int(counts[kind].sum())
        pieces += arrays
    values = np.concatenate(pieces) if pieces else np.empty(0)
    return _JointStates(
        np.fromiter((message.header.stamp.sec for message in messages), np.int64, count),
        np.fromiter((message.header.stamp.nanosec for message in messages), np.int64, count),
        same, counts, starts, values, names.__getitem__)


def _cdr_joint_states(raws) -> Optional[_JointStates]:
    """Return the fields of little-endian CDR JointState messages, or None to deserialize."""
    count = len(raws)
    if not count:
        return None
    # Each message starts 4 bytes before an 8-byte boundary, so that its payload (after the
    # 4-byte encapsulation header) is 8-aligned and its float64 arrays can be read in place.
    lengths = np.fromiter(map(len, raws), np.int64, count)
    padded = (lengths + 4 + 7) // 8 * 8
    offsets = np.cumsum(padded) - padded + 4
    pieces = []
    for raw, padding in zip(raws, (padded - lengths).tolist()):
        pieces += (raw, bytes(padding))
    blob = b'\0' * 4 + b''.join(pieces)
    data = np.frombuffer(blob, dtype=np.uint8)
    table = np.empty((count, 10), dtype=np.int64)
    if not _parse_joint_state_cdr(data, offsets, lengths, table):
        return None
    values = np.frombuffer(blob, dtype=np.float64, count=len(blob) // 8)
    same = np.zeros(count, dtype=bool)
    _same_names(data, table, same)

    decoded = {}  # name block -> names: two publishers taking turns decode twice, not always

    def names(number):
        at, stop = int(table[number, 2]), int(table[number, 3])
        block = blob[at:stop]  # starts 4-aligned in its payload, so its bytes say it all
        if block not in decoded:
            decoded[block] = _decode_names(blob, at, stop, int(offsets[number]) + 4)
        return decoded[block]

    return _JointStates(table[:, 0], table[:, 1], same,
                        {kind: table[:, 4 + 2 * place] for place, kind in enumerate(_KIND_NAMES)},
                        {kind: table[:, 5 + 2 * place] for place, kind in enumerate(_KIND_NAMES)},
                        values, names)


def _decode_names(blob: bytes, at: int, stop: int, payload: int) -> tuple:
    """Return the strings of the CDR sequence blob[at:stop] (aligned relative to payload)."""
    found, place = [], at + 4
    for _ in range(int.from_bytes(blob[at:at + 4], 'little')):
        place = payload + -(-(place - payload) // 4) * 4
        size = int.from_bytes(blob[place:place + 4], 'little')
        found.append(blob[place + 4:place + 4 + size].rstrip(b'\0').decode('utf-8', 'replace'))
        place += 4 + size
    if place > stop:
        raise ValueError('corrupt name sequence')
    return tuple(found)


@njit(inline='always')
def _cdr_uint32(data, at):
    return (np.int64(data[at]) | (np.int64(data[at + 1]) << 8) | (np.int64(data[at + 2]) << 16)
            | (np.int64(data[at + 3]) << 24))


@njit(cache=True, nogil=True)
def _parse_joint_state_cdr(data, offsets, lengths, table):
    """
    Fill ``table`` from little-endian CDR JointState messages; return False if one is not such.

    Per message: sec, nanosec, the name block [start, end), then (count, first float64 index)
    of position, velocity and effort. At the first message that is not plain little-endian
    CDR of a JointState it returns False (the caller then deserializes them all).
    """
    for message in range(offsets.shape[0]):
        begin = offsets[message]
        end = begin + lengths[message]
        if lengths[message] < 4 or data[begin] != 0 or data[begin + 1] != 1:
            return False  # not CDR_LE
        payload = begin + 4
        at = payload
        if at + 12 > end:
            return False
        seconds = _cdr_uint32(data, at)
        if seconds >= 2 ** 31:
            seconds -= 2 ** 32  # int32
        table[message, 0] = seconds
        table[message, 1] = _cdr_uint32(data, at + 4)
        at = at + 8 + 4 + _cdr_uint32(data, at + 8)  # frame_id
        at = payload + (at - payload + 3) // 4 * 4
        if at + 4 > end:
            return False
        table[message, 2] = at
        names = _cdr_uint32(data, at)
        at += 4
        for _ in range(names):
            at = payload + (at - payload + 3) // 4 * 4
            if at + 4 > end:
                return False
            size = _cdr_uint32(data, at)
            if size < 1 or at + 4 + size > end or data[at + 3 + size] != 0:
                return False
            at += 4 + size
        table[message, 3] = at
        for kind in range(3):
            at = payload + (at - payload + 3) // 4 * 4
            if at + 4 > end:
                return False
            size = _cdr_uint32(data, at)
            at += 4
            if size > 0:
                at = payload + (at - payload + 7) // 8 * 8
            if at + 8 * size > end:
                return False
            table[message, 4 + 2 * kind] = size
            table[message, 5 + 2 * kind] = at // 8
            at += 8 * size
        if end - at >= 8:  # more than padding left: not the message this reads
            return False
    return True


@njit(cache=True, nogil=True)
def _same_names(data, table, same):
    """Set same[m] where message m's name block equals message m - 1's, byte for byte."""
    same[0] = False
    for message in range(1, table.shape[0]):
        at, stop = table[message, 2], table[message, 3]
        before, before_stop = table[message - 1, 2], table[message - 1, 3]
        equal = stop - at == before_stop - before
        if equal:
            for index in range(stop - at):
                if data[at + index] != data[before + index]:
                    equal = False
                    break
        same[message] = equal


class _Stamp:
    """A header stamp for messages (sec, nanosec)."""

    __slots__ = ('sec', 'nanosec')

    def __init__(self, seconds, nanoseconds):
        self.sec, self.nanosec = int(seconds), int(nanoseconds)


def _joint_state_recording(name, topic, joint_names, fields: _JointStates,
                           received_stamps: np.ndarray) -> Recording:
    """Check the messages' fields and return the recording of the model's joints."""
    # The joint layout is looked up only where the names change.
    count = len(fields.same_names)
    changes = np.flatnonzero(~fields.same_names)
    run_of = np.cumsum(~fields.same_names) - 1
    layouts = {}
    run_layouts = []
    for number in changes.tolist():
        key = fields.names(number)
        layout = layouts.get(key) or layouts.setdefault(key, _Layout(key, joint_names))
        if layout.problem is not None:
            at = _Stamp(fields.seconds[number], fields.nanoseconds[number])
            raise _message_error(name, topic, number, at, layout.problem)
        run_layouts.append(layout)
    skip = np.array([layout.skip for layout in run_layouts], dtype=bool)
    numbers = np.flatnonzero(~skip[run_of]) if count else np.empty(0, dtype=np.int64)
    samples = len(numbers)
    skipped = count - samples
    if not samples:
        detail = (f'; {skipped} name none of the model joints ({", ".join(joint_names)})'
                  if skipped else '')
        raise ConfigError(f'{name}: no {JOINT_STATE_TYPE} messages with the model joints on '
                          f'{topic}{detail}')

    def stamp(row):
        return _Stamp(fields.seconds[numbers[row]], fields.nanoseconds[numbers[row]])

    dof = len(joint_names)
    runs = run_of[numbers]
    widths = np.array([layout.width for layout in run_layouts], dtype=np.int64)[runs]
    columns = np.array([layout.columns if not layout.skip else np.full(dof, -1)
                        for layout in run_layouts], dtype=np.int64).reshape(-1, dof)[runs]
    lengths = {kind: fields.counts[kind][numbers] for kind in _KIND_NAMES}
    for kind, lengths_of_kind in lengths.items():
        allowed = (lengths_of_kind == widths) | ((lengths_of_kind == 0) & (kind != 'position'))
        if not allowed.all():
            row = int(np.argmin(allowed))
            raise _message_error(name, topic, int(numbers[row]), stamp(row),
                                 f'has {lengths_of_kind[row]} {kind} values for {widths[row]} '
                                 'names')
    stamps = fields.seconds[numbers] * 1_000_000_000 + fields.nanoseconds[numbers]
    notes = []
    if skipped:
        notes.append(f'{skipped} {topic} messages without any model joint skipped')
    if not stamps.any():
        stamps = received_stamps[numbers]
        notes.append('header stamps are all zero: time is the bag receive time')
    arrays = {}
    for kind in _KIND_NAMES:
        if kind == 'position' or lengths[kind].all():
            arrays[kind] = fields.values[fields.starts[kind][numbers][:, None] + columns]
    if samples < 2:
        raise ConfigError(f'{name}: 1 {topic} message with the model joints; a recording needs '
                          'at least 2')
    _check_increasing(name, stamps, lambda row: (
        f'message {numbers[row]} (stamp {_format_stamp(stamps[row])})'))
    time = (stamps - stamps[0]) * 1e-9
    return _recording(time, arrays, joint_names, name, stamps, notes)


def _message_error(name, topic, number, stamp, problem) -> ConfigError:
    return ConfigError(f'{name}: {topic} message {number} (stamp '
                       f'{_format_stamp(stamp.sec * 1_000_000_000 + stamp.nanosec)}): {problem}')


def _format_stamp(stamp_ns: int) -> str:
    seconds, nanoseconds = divmod(int(stamp_ns), 1_000_000_000)
    return f'{seconds}.{nanoseconds:09d} s'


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


# --- Writers --------------------------------------------------------------------------------

def _write_error(path: str, error: OSError) -> ConfigError:
    reason = error.strerror or _one_line(error)
    return ConfigError(f'{os.path.abspath(path)}: cannot write: {reason}')


def _temporary_sibling(path: str) -> str:
    directory, base = os.path.split(os.path.abspath(path))
    return os.path.join(directory, f'.{base}.{uuid.uuid4().hex[:12]}.tmp')


def write_csv(path, time, columns: Dict[str, np.ndarray], header_comments=()) -> None:
    """
    Write a CSV file atomically: a ``time`` column, then ``columns`` in their order.

    Values are written in full precision (Python's shortest round-trip form), so
    :func:`read_recording` reads back the same float64 values bit for bit.

    :param path: the file to create or replace.
    :param time: sample times [s], shape (samples,).
    :param columns: column name -> values, each of shape (samples,) (name them
        ``position.<joint>``, ``effort.<joint>``, ... to make the file a recording).
    :param header_comments: lines written before the header row, each after ``# ``.
    :raises ConfigError: naming the full path and the reason if the file cannot be written.
    :raises ValueError: for a column of the wrong shape or a name that would not read back.
    """
    time = np.asarray(time, dtype=np.float64)
    names = ['time', *columns]
    for column in columns:
        if re.search(r'[,\r\n]', column) or column != column.strip() or column == 'time':
            raise ValueError(f'column name {column!r}: no commas, newlines or outer spaces, '
                             'and not time (the first column)')
    table = np.empty((len(time), len(names)))
    table[:, 0] = time
    for place, (column, values) in enumerate(columns.items(), start=1):
        values = np.asarray(values, dtype=np.float64)
        if values.shape != time.shape:
            raise ValueError(f'column {column}: shape {values.shape}, expected {time.shape}')
        table[:, place] = values
    comments = ''.join(f'# {line}'.rstrip() + '\n' for text in header_comments
                       for line in str(text).splitlines() or [''])

    def write(stream):
        stream.write((comments + ','.join(names) + '\n').encode('utf-8'))
        for first in range(0, len(table), _WRITE_ROWS):
            stream.write(_csv_rows(table[first:first + _WRITE_ROWS]))

    _write_atomically(os.fspath(path), write)


# Fast path of the CSV writer: Python's repr (shortest round-trip digits) costs some 600 ns
# per number. This makes the same digits: of the correctly rounded 15-, 16- and 17-digit
# decimals of x (from x 10^k in double-double arithmetic), the first that lies inside x's
# rounding interval (so reads back as x), trailing zeros dropped, laid out as repr does. A
# block with a value it cannot decide (within 1e-9 of a tie or of the interval's edge, |x|
# beyond 1e+-250) is written by repr instead.

_INT_POWERS = np.array([10 ** power for power in range(19)], dtype=np.int64)
_DIGIT_PAIRS = np.frombuffer(''.join(f'{pair:02d}' for pair in range(100)).encode(), np.uint8)
_FIELD_WIDTH = 25  # the longest repr of a float64 ('-2.2250738585072014e-308') and a comma
_WRITE_ROWS = 1 << 15


@njit(inline='always')
def _shortest_digits(value, power_high, power_low):
    """Return (digits, count, decimal exponent, certain) of repr's form of ``value`` > 0."""
    estimate = int(math.floor(math.log10(value)))
    if estimate < -_EXPONENT_LIMIT or estimate > _EXPONENT_LIMIT:
        return np.int64(0), 0, 0, False
    # log10 rounds up just below a power of ten; the tabulated powers settle it.
    if value < power_high[_POWER_RANGE + estimate]:
        estimate -= 1
    elif value >= power_high[_POWER_RANGE + estimate + 1]:
        estimate += 1
    # y = value 10^scale in [1e16, 1e17) as top + fraction, 0 <= fraction < 1; past 2^53 only
    # integer arithmetic is exact.
    for _ in range(2):
        scale = 16 - estimate
        product, error = _two_product(value, power_high[_POWER_RANGE + scale])
        tail = error + value * power_low[_POWER_RANGE + scale]
        high = product + tail
        low = tail - (high - product)
        whole = math.floor(high)
        fraction = (high - whole) + low
        shift = math.floor(fraction)
        fraction -= shift
        top = np.int64(whole) + np.int64(shift)
        if top >= _INT_POWERS[17]:
            estimate += 1
        elif top < _INT_POWERS[16]:
            estimate -= 1
        else:
            break
    else:
        return np.int64(0), 0, 0, False
    exact = 0 <= scale <= 22  # 10^scale and so y are exact: a tie is a true tie
    # Half the spacing of doubles at value, in units of y; below a power of two it halves.
    mantissa, power = math.frexp(value)
    above = math.ldexp(power_high[_POWER_RANGE + scale], power - 54)
    below = 0.5 * above if mantissa == 0.5 else above
    for count in range(15, 18):
        divisor = _INT_POWERS[17 - count]
        base = top // divisor
        part = ((top % divisor) + fraction) / divisor  # y / divisor = base + part
        if abs(part - 0.5) < 1e-9 and not (exact and part == 0.5):
            return np.int64(0), 0, 0, False
        candidates = (base + 1, 1.0 - part) if part > 0.5 or (
            part == 0.5 and base % 2 == 1) else (base, -part)
        for attempt in range(2):
            digits, offset = candidates
            limit = (above if offset > 0.0 else below) / divisor
            if abs(abs(offset) - limit) < 1e-9 * limit:
                return np.int64(0), 0, 0, False
            if abs(offset) < limit:
                # The nearest count-digit decimal reads back as value: the shortest.
                exponent = estimate
                if digits == _INT_POWERS[count]:
                    digits = _INT_POWERS[count - 1]
                    exponent += 1
                while digits % 10 == 0:
                    digits //= 10
                    count -= 1
                return digits, count, exponent, True
            if offset > 0.0:
                break
            # Below a power of two the doubles are closer together: the nearest decimal may
            # fall outside value's rounding interval while the next one up is inside.
            candidates = (base + 1, 1.0 - part)
    return np.int64(0), 0, 0, False


@njit(inline='always')
def _put(out, at, text):
    """Write the bytes ``text`` (a tuple of character codes) at out[at:]; return the end."""
    for place in range(len(text)):
        out[at + place] = text[place]
    return at + len(text)


@njit(inline='always')
def _put_digits(out, at, digits, count):
    """Write the ``count`` decimal digits of ``digits`` (leading zeros included), two a step."""
    place = at + count
    while place - at >= 2:
        pair = digits % 100
        digits //= 100
        place -= 2
        out[place] = _DIGIT_PAIRS[2 * pair]
        out[place + 1] = _DIGIT_PAIRS[2 * pair + 1]
    if place > at:
        out[at] = 48 + digits % 10
    return at + count


@njit(inline='always')
def _format_number(value, out, at, power_high, power_low):
    """Write repr(value) at out[at:]; return the end, or -1 if unsure."""
    if value != value:
        return _put(out, at, (110, 97, 110))
    if value == np.inf:
        return _put(out, at, (105, 110, 102))
    if value == -np.inf:
        return _put(out, at, (45, 105, 110, 102))
    if value == 0.0:
        if math.copysign(1.0, value) < 0.0:
            return _put(out, at, (45, 48, 46, 48))
        return _put(out, at, (48, 46, 48))
    if value < 0.0:
        out[at] = 45
        at += 1
        value = -value
    digits, count, exponent, certain = _shortest_digits(value, power_high, power_low)
    if not certain:
        return -1
    if exponent < -4 or exponent >= 16:
        lead = digits // _INT_POWERS[count - 1]
        out[at] = 48 + lead
        at += 1
        if count > 1:
            out[at] = 46
            at = _put_digits(out, at + 1, digits - lead * _INT_POWERS[count - 1], count - 1)
        out[at] = 101
        out[at + 1] = 45 if exponent < 0 else 43
        magnitude = abs(exponent)
        return _put_digits(out, at + 2, magnitude, 3 if magnitude >= 100 else 2)
    if exponent < 0:
        at = _put(out, at, (48, 46))
        for _ in range(-exponent - 1):
            out[at] = 48
            at += 1
        return _put_digits(out, at, digits, count)
    whole = exponent + 1
    if count <= whole:
        at = _put_digits(out, at, digits, count)
        for _ in range(whole - count):
            out[at] = 48
            at += 1
        return _put(out, at, (46, 48))
    tail = count - whole
    at = _put_digits(out, at, digits // _INT_POWERS[tail], whole)
    out[at] = 46
    return _put_digits(out, at + 1, digits % _INT_POWERS[tail], tail)


@njit(cache=True)
def _format_rows(table, out, power_high, power_low):
    """Write ``table`` as CSV rows into ``out``; return the bytes written, or -1 if unsure."""
    at = 0
    rows, columns = table.shape
    for row in range(rows):
        for column in range(columns):
            at = _format_number(table[row, column], out, at, power_high, power_low)
            if at < 0:
                return -1
            out[at] = 44 if column + 1 < columns else 10
            at += 1
    return at


def _csv_rows(table: np.ndarray) -> bytes:
    """Return the rows of ``table`` as CSV text, every value in repr's shortest exact form."""
    out = np.empty(table.size * _FIELD_WIDTH, dtype=np.uint8)
    length = _format_rows(table, out, *_powers_of_ten())
    if length >= 0:
        return out[:length].tobytes()
    row_format = ','.join(['%r'] * table.shape[1]) + '\n'
    return ((row_format * len(table)) % tuple(table.ravel().tolist())).encode('ascii')


def _write_atomically(path: str, write) -> None:
    temporary = _temporary_sibling(path)
    try:
        descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as error:
        raise _write_error(path, error) from error
    try:
        with open(descriptor, 'wb') as stream:
            write(stream)
        os.replace(temporary, path)
    except OSError as error:
        _remove_quietly(temporary)
        raise _write_error(path, error) from error
    except BaseException:
        _remove_quietly(temporary)
        raise


def _remove_quietly(path: str) -> None:
    try:
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path)
        else:
            os.remove(path)
    except FileNotFoundError:
        pass


def write_joint_state_bag(path, stamps_ns, joint_names: Sequence[str], position,
                          velocity=None, effort=None, topic: str = '/joint_torques',
                          storage: str = 'mcap') -> None:
    """
    Write ``sensor_msgs/msg/JointState`` messages to a new ROS 2 bag directory, atomically.

    Message ``i`` carries header stamp ``stamps_ns[i]`` (also its bag receive time), so the bag
    plays in step with the recording it was computed from (rviz, PlotJuggler). The bag is
    written into a temporary sibling directory and renamed when complete; an existing ``path``
    is not replaced (a directory is too much to delete by mistake).

    :param path: the bag directory to create.
    :param stamps_ns: header stamps [ns], int, shape (samples,).
    :param joint_names: the names for every message.
    :param position: [rad | m], shape (samples, dof).
    :param velocity: [rad/s | m/s], shape (samples, dof), or None.
    :param effort: [N m | N], shape (samples, dof), or None.
    :param topic: the topic to write.
    :param storage: ``'mcap'`` (the Jazzy default) or ``'sqlite3'``.
    :raises ConfigError: if rosbags is missing, ``path`` exists or cannot be written.
    :raises ValueError: for arrays of the wrong shape or an unknown storage.
    """
    name = os.fspath(path)
    if storage not in BAG_STORAGES:
        raise ValueError(f'storage must be one of {", ".join(BAG_STORAGES)}, got {storage!r}')
    stamps = np.asarray(stamps_ns)
    if stamps.ndim != 1 or not np.issubdtype(stamps.dtype, np.integer):
        raise ValueError(f'stamps_ns must be a 1-D integer array, got {stamps.dtype} '
                         f'{stamps.shape}')
    if stamps.size and not 0 <= stamps.min() <= stamps.max() < 2 ** 31 * 1_000_000_000:
        raise ValueError('stamps_ns must be in [0, 2^31 s) (builtin_interfaces/Time.sec is '
                         f'int32), got {stamps.min()} .. {stamps.max()}')
    joint_names = [str(joint) for joint in joint_names]
    shape = (len(stamps), len(joint_names))
    arrays = []
    for label, values in (('position', position), ('velocity', velocity), ('effort', effort)):
        if values is None and label != 'position':
            arrays.append(None)
            continue
        values = np.ascontiguousarray(values, dtype=np.float64)
        if values.shape != shape:
            raise ValueError(f'{label}: shape {values.shape}, expected {shape}')
        arrays.append(values)
    highlevel, rosbag2, serde, typesys = _import_rosbags()
    if os.path.lexists(name):
        raise ConfigError(f'{os.path.abspath(name)}: exists already; choose a new bag name')
    directory, base = os.path.split(os.path.abspath(name))
    try:
        scratch = tempfile.mkdtemp(prefix=f'.{base}.', suffix='.tmp', dir=directory)
    except OSError as error:
        raise _write_error(name, error) from error
    try:
        bag = os.path.join(scratch, base)
        _write_bag(bag, rosbag2, typesys, stamps, joint_names, arrays, topic, storage)
        os.rename(bag, name)
    except OSError as error:
        raise _write_error(name, error) from error
    except rosbag2.WriterError as error:
        raise ConfigError(f'{os.path.abspath(name)}: cannot write the bag: '
                          f'{_one_line(error)}') from error
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _write_bag(bag, rosbag2, typesys, stamps, joint_names, arrays, topic, storage):
    typestore = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
    types = typestore.types
    joint_state = types[JOINT_STATE_TYPE]
    header = types['std_msgs/msg/Header']
    time_type = types['builtin_interfaces/msg/Time']
    empty = np.empty(0)
    plugin = {'mcap': rosbag2.StoragePlugin.MCAP, 'sqlite3': rosbag2.StoragePlugin.SQLITE3}
    with rosbag2.Writer(bag, version=9, storage_plugin=plugin[storage]) as writer:
        connection = writer.add_connection(topic, JOINT_STATE_TYPE, typestore=typestore)
        serialize = typestore.serialize_cdr
        position, velocity, effort = (empty if values is None else values for values in arrays)
        for number, stamp in enumerate(stamps.tolist()):
            seconds, nanoseconds = divmod(stamp, 1_000_000_000)
            message = joint_state(
                header=header(stamp=time_type(sec=seconds, nanosec=nanoseconds), frame_id=''),
                name=joint_names,
                position=position[number],
                velocity=velocity[number] if velocity.size else empty,
                effort=effort[number] if effort.size else empty)
            writer.write(connection, stamp, serialize(message, JOINT_STATE_TYPE))


def _compile():
    with tempfile.TemporaryDirectory() as directory:
        path = os.path.join(directory, 'compile.csv')
        write_csv(path, np.array([0.0, 0.1]), {'position.j': np.array([0.25, -0.5])})
        read_recording(path, ('j',))
    # The bag reader's kernels, on an empty JointState (no rosbags needed).
    message = np.zeros(36, dtype=np.uint8)
    message[1] = 1
    message[16] = 1
    table = np.empty((1, 10), dtype=np.int64)
    _parse_joint_state_cdr(message, np.zeros(1, dtype=np.int64), np.full(1, 36), table)
    _same_names(message, table, np.empty(1, dtype=bool))


register_kernels((_count_lines, _parse_rows, _format_rows, _parse_joint_state_cdr,
                  _same_names), _compile)
