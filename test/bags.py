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


"""ROS 2 bags for the tests, written with rosbags' own writer (imported when used)."""

JOINT_STATE = 'sensor_msgs/msg/JointState'


def typestore():
    """Return rosbags' Jazzy type store."""
    from rosbags.typesys import get_typestore, Stores
    return get_typestore(Stores.ROS2_JAZZY)


def joint_state(store, stamp_ns, names, position, velocity=(), effort=(), frame_id=''):
    """Return a rosbags JointState stamped ``stamp_ns`` [ns]."""
    import numpy as np

    types = store.types
    seconds, nanoseconds = divmod(int(stamp_ns), 1_000_000_000)
    return types[JOINT_STATE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=seconds, nanosec=nanoseconds),
            frame_id=frame_id),
        name=list(names), position=np.asarray(position, dtype=float),
        velocity=np.asarray(velocity, dtype=float), effort=np.asarray(effort, dtype=float))


def write_bag(path, storage, topics, little_endian=True):
    """
    Write a bag with rosbags' own writer.

    :param path: the bag directory.
    :param storage: 'mcap' or 'sqlite3'.
    :param topics: topic -> (message type, [(receive stamp [ns], message), ...]).
    :param little_endian: the messages' CDR byte order.
    :return: path.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    store = typestore()
    plugin = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage]
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        for topic, (msgtype, messages) in topics.items():
            connection = writer.add_connection(topic, msgtype, typestore=store)
            for stamp, message in messages:
                writer.write(connection, stamp, store.serialize_cdr(
                    message, msgtype, little_endian=little_endian))
    return path
