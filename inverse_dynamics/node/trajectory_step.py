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
Feed-forward efforts of a planned trajectory, without ROS: every point's effort filled in.

A ``trajectory_msgs/JointTrajectory`` (any object with its fields: ``joint_names`` and
``points`` with ``positions``, ``velocities``, ``accelerations``, ``effort``) names the model's
joints in some order; :class:`TrajectoryStep` checks it, computes tau(q_d, qd_d, qdd_d) of all
points in one compiled batch call (saturated to the effort limits, with the payload, friction
and term switches of the configuration), and writes each point's ``effort`` in the message's
joint order, leaving everything else as it was. This is the effort feed-forward that
ros2_control's ``joint_trajectory_controller`` takes. Units: rad, m, s, N m, N.
"""

import array
from typing import Any, Dict, Mapping

from inverse_dynamics.mathematics.dynamics import prepare
from inverse_dynamics.mathematics.model import RobotModel
from inverse_dynamics.node.joint_step import remember_index
import numpy as np

_FIELDS = ('positions', 'velocities', 'accelerations')
_INDEX_CACHE_SIZE = 16


class TrajectoryStep:
    """
    One configuration's trajectory feed-forward: lookup by name, checks, the batch of efforts.

    After :meth:`compute` accepted a message, its points' ``effort`` are filled;
    :attr:`missing_acceleration` says whether some point had no accelerations (its inertial
    term is then absent) and :attr:`saturated` counts the clipped efforts.
    """

    def __init__(self, model: RobotModel, options: Mapping[str, Any]):
        """
        Prepare the step.

        :param model: the robot.
        :param options: the checked node options (the term switches are read).
        """
        self.model = model
        self.joint_names = model.joint_names
        self.prepared = prepare(model)
        self.include_inertia = options['include_inertia']
        self.include_coriolis = options['include_coriolis']
        self.include_friction = options['include_friction']
        self.include_gravity = options['include_gravity']
        self.missing_acceleration = False
        self.saturated = 0
        self._index_cache: Dict[tuple, Any] = {}

    def _gather(self, points, field: str, count: int, optional: bool):
        """Return a field of every point as (points, joints) in message order, or a problem."""
        values = [getattr(point, field) for point in points]
        lengths = {len(value) for value in values}
        if optional and lengths == {0}:
            return None
        if lengths != {count}:
            bad = next(index for index, value in enumerate(values) if len(value) != count)
            return ('length_mismatch', f'point {bad} has {len(values[bad])} {field} for '
                                       f'{count} joints')
        # The message arrays are array.array buffers: one copy of all of them.
        return np.frombuffer(b''.join(values), dtype=np.float64).reshape(len(points), count)

    def compute(self, message):
        """
        Fill the efforts of every point of ``message``.

        :param message: a ``trajectory_msgs/JointTrajectory`` (or an object with its fields).
        :return: None if accepted, else ``(reason, detail)`` with a reason of
            :data:`~inverse_dynamics.node.joint_step.TRAJECTORY_DROP_REASONS`.
        """
        names = tuple(message.joint_names)
        index = self._index_cache.get(names)
        if index is None:
            index = remember_index(self._index_cache, _INDEX_CACHE_SIZE, names,
                                   self.joint_names, other_joints=False)
        if index.__class__ is tuple:
            return index
        points = message.points
        count = len(names)
        gathered = {}
        for field in _FIELDS:
            values = self._gather(points, field, count, optional=field != 'positions')
            if values.__class__ is tuple:
                return values
            gathered[field] = values
        samples = (len(points), count)
        zeros = np.zeros(samples)
        q = gathered['positions']
        qd = zeros if gathered['velocities'] is None else gathered['velocities']
        qdd = zeros if gathered['accelerations'] is None else gathered['accelerations']
        for field, values in (('positions', q), ('velocities', qd), ('accelerations', qdd)):
            if not np.isfinite(values).all():
                point = int(np.flatnonzero(~np.isfinite(values).all(axis=1))[0])
                return 'non_finite', f'non-finite {field} in point {point}'
        self.missing_acceleration = gathered['accelerations'] is None
        # Model order for the kernel, message order for the answer.
        q = np.ascontiguousarray(q[:, index])
        qd = np.ascontiguousarray(qd[:, index])
        rigid_qd = qd if self.include_coriolis else zeros
        qdd = np.ascontiguousarray(qdd[:, index]) if self.include_inertia else zeros
        tau = np.empty(samples)
        flags = np.zeros(samples, dtype=bool)
        clipped = self.prepared.saturated_batch_into(
            q, rigid_qd, qdd, qd if self.include_friction else zeros, tau, flags,
            self.include_gravity)
        if clipped < 0:
            return 'non_finite_effort', 'efforts overflowed'
        self.saturated = clipped
        answer = np.empty(samples)
        answer[:, index] = tau
        for point, row in zip(points, answer):
            point.effort = array.array('d', row.tobytes())
        return None
