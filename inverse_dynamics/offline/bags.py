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
ROS 2 bags of ``sensor_msgs/JointState``: the reader and the writer.

The messages on one topic are read by joint name and timed by their header stamps, with
rosbags (pure Python, both storage formats, no ROS install), an optional dependency imported
only when a bag is read or written. Its reader iterates the messages; their little-endian CDR
is decoded by one compiled pass over all of them (100 000 messages in 0.07 s, against 0.9 s
for rosbags' deserializer), anything else by rosbags. The writer is atomic.
"""

from dataclasses import dataclass
import os
from pathlib import Path
import struct
import tempfile
from typing import Dict, Optional, Sequence, Tuple

from inverse_dynamics.mathematics.compilation import argument_type, register_kernels
from inverse_dynamics.mathematics.model import ConfigError
from inverse_dynamics.offline.csv_files import _check_increasing
from inverse_dynamics.offline.outputs import one_line, write_output
from numba import njit, types
import numpy as np

JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
BAG_STORAGES = ('mcap', 'sqlite3')
ROSBAGS_HINT = ('reading and writing ROS 2 bags needs the Python package rosbags: '
                'pip install rosbags (or run make in the inverse_dynamics repository)')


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


def read_bag(name: str, kind: str, joint_names: Tuple[str, ...], topic: str):
    """
    Read the JointState messages on ``topic`` of a ROS 2 bag, by joint name.

    :param name: the bag directory or storage file.
    :param kind: ``directory``, ``mcap`` or ``sqlite3``.
    :param joint_names: the model's joints, in model order.
    :param topic: the ``sensor_msgs/msg/JointState`` topic.
    :return: (time, arrays by kind, stamps [ns], notes), the fields of a recording.
    :raises ConfigError: one line naming the bag and what is wrong with it.
    """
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
            raise ConfigError(f'{name}: cannot read the bag: {one_line(error)}') from error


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


def _read_joint_states(name, reader, joint_names, topic):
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
                           received_stamps: np.ndarray):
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
    return time, arrays, stamps, notes


def _message_error(name, topic, number, stamp, problem) -> ConfigError:
    return ConfigError(f'{name}: {topic} message {number} (stamp '
                       f'{_format_stamp(stamp.sec * 1_000_000_000 + stamp.nanosec)}): {problem}')


def _format_stamp(stamp_ns: int) -> str:
    seconds, nanoseconds = divmod(int(stamp_ns), 1_000_000_000)
    return f'{seconds}.{nanoseconds:09d} s'


def write_joint_state_bag(path, stamps_ns, joint_names: Sequence[str], position,
                          velocity=None, effort=None, topic: str = '/joint_torques',
                          storage: str = 'mcap') -> None:
    """
    Write ``sensor_msgs/msg/JointState`` messages to a new ROS 2 bag directory, atomically.

    Message ``i`` carries header stamp ``stamps_ns[i]`` (also its bag receive time), so the bag
    plays in step with the recording it was computed from (rviz, PlotJuggler). The bag is
    written whole or not at all (:func:`inverse_dynamics.offline.outputs.write_output`); an
    existing ``path`` is not replaced (a directory is too much to delete by mistake).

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
    write_output(name, lambda bag: _write_bag(bag, rosbag2, typesys, stamps, joint_names, arrays,
                                              topic, storage),
                 directory=True, errors=(rosbag2.WriterError,))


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


# The messages' bytes are read-only (numpy views of bytes); the tables are written.
register_kernels('bag reader', {
    _parse_joint_state_cdr: (argument_type(1, types.uint8), argument_type(1, types.int64),
                             argument_type(1, types.int64),
                             argument_type(2, types.int64, writable=True)),
    _same_names: (argument_type(1, types.uint8), argument_type(2, types.int64),
                  argument_type(1, types.boolean, writable=True)),
})
