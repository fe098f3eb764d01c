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
CSV recordings: the reader and the writer, both compiled, both exact to the last bit.

The format: one header row naming the columns (``#`` comment lines may precede it),
``time`` [s] and ``position.<joint>`` for every model joint, optionally ``velocity.<joint>``,
``acceleration.<joint>`` and ``effort.<joint>`` (for every joint or for none); other columns
are ignored. Plain decimal numbers are read by compiled code that rounds as ``float()`` does;
any other file goes to ``np.loadtxt``, which also finds the line of any error. Numbers are
written as ``repr`` writes them (the shortest digits that read back bit for bit), by compiled
code; the writer is atomic (:mod:`inverse_dynamics.offline.outputs`).
"""

from concurrent.futures import ThreadPoolExecutor
from fractions import Fraction
from functools import lru_cache
import io
import math
import mmap
import os
import re
from typing import Dict, Tuple
import warnings

from inverse_dynamics.mathematics.compilation import argument_type, register_kernels
from inverse_dynamics.mathematics.model import ConfigError
from inverse_dynamics.offline.outputs import write_atomically
from numba import njit, types
import numpy as np

KINDS = ('position', 'velocity', 'acceleration', 'effort')


def read_csv_file(name: str, joint_names: Tuple[str, ...]):
    """
    Read a CSV recording (see :mod:`inverse_dynamics.offline.recording` for the format).

    :param name: the file.
    :param joint_names: the model's joints, in model order.
    :return: (time, arrays by kind, stamps [ns], notes), the fields of a recording.
    :raises ConfigError: one line naming the file, the line and what is wrong.
    """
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


def _csv_recording(name: str, content, joint_names: Tuple[str, ...]):
    """Return the recording fields of a CSV file's ``content`` (bytes or a read-only mmap)."""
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
    return time, arrays, np.round(time * 1e9), ()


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

    write_atomically(os.fspath(path), write)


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


# Inputs read-only (the file's bytes are), outputs writable.
register_kernels('CSV reader', {
    _count_lines: (argument_type(1, types.uint8), types.int64, types.int64),
    _parse_rows: (argument_type(1, types.uint8), types.int64, types.int64, types.int64,
                  argument_type(1, types.int64), argument_type(1, types.int64), types.int64,
                  argument_type(1, writable=True), argument_type(2, types.int64, writable=True),
                  argument_type(1), argument_type(1)),
})
register_kernels('CSV writer', {
    _format_rows: (argument_type(2), argument_type(1, types.uint8, writable=True),
                   argument_type(1), argument_type(1)),
})
