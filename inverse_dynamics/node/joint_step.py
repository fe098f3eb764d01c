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
The node's per-message step, without ROS: a joint state in, efforts or a drop reason out.

:class:`JointStep` holds one configuration's hot path: the model prepared for the kernels, the
velocity and acceleration sources, the term switches, the lookup of model joints by name in a
message, and the output buffers (the node's reused messages). It reads any object with the
fields of ``sensor_msgs/JointState`` (``name``, ``position``, ``velocity``, ``effort``,
``header.stamp.sec`` / ``nanosec``) and validates it: every reason to drop a message is here, in
:data:`DROP_REASONS`. :class:`ObserverStep` runs the external-torque observer on the accepted
messages' efforts (every reason to skip one is in :data:`OBSERVER_SKIP_REASONS`), with its
collision detector. :class:`Statistics` keeps the node's counters across configurations,
throttles the warnings and computes the diagnostic values. Units: rad, m, s, N m, N.
"""

import time
from typing import Any, Dict, Mapping, Optional, Sequence

from inverse_dynamics.mathematics.differentiation import Differentiator
from inverse_dynamics.mathematics.dynamics import frame_placement, prepare
from inverse_dynamics.mathematics.kernels import _frame_wrench, gather_finite
from inverse_dynamics.mathematics.model import (
    check_number, ConfigError, MAGNITUDE_LIMIT, RobotModel)
from inverse_dynamics.mathematics.observer import (
    CollisionDetector, DEFAULT_DAMPING, MomentumObserver)
from inverse_dynamics.node.configuration import check_wrench_frame
from inverse_dynamics.node.options import NODE_OPTIONS
import numpy as np

# Drop reasons, in the order the diagnostics list them.
DROP_REASONS = (
    'no_model',           # robot_description mode, no valid description received yet
    'missing_joint',      # a model joint is not in JointState.name
    'duplicate_names',    # JointState.name lists a joint twice
    'length_mismatch',    # position (or a non-empty velocity) differs in length from name
    'missing_velocity',   # velocity_source message, but JointState.velocity is empty
    'non_finite',         # NaN or infinity in a used position or velocity
    'non_finite_effort',  # the efforts overflowed (absurd but finite input)
    'internal_error',     # a bug: logged with its exception, the node keeps running
)
# Why a trajectory is dropped, in the order the diagnostics list them.
TRAJECTORY_DROP_REASONS = (
    'no_model',           # robot_description mode, no valid description received yet
    'missing_joint',      # a model joint is not in joint_names
    'unknown_joint',      # joint_names has a joint the model does not have
    'duplicate_names',    # joint_names lists a joint twice
    'length_mismatch',    # a point's positions (or non-empty velocities, accelerations) differ
    'non_finite',         # NaN or infinity in a point
    'non_finite_effort',  # the efforts overflowed (absurd but finite input)
    'internal_error',     # a bug: logged with its exception, the node keeps running
)
RESET_REASONS = ('backwards', 'repeated', 'gap')
# Why the observer skips an accepted message (its efforts still come out), in diagnostics order.
OBSERVER_SKIP_REASONS = (
    'missing_effort',       # JointState.effort is empty
    'effort_length',        # JointState.effort differs in length from name
    'non_finite_effort',    # NaN or infinity in a model joint's effort
    'non_finite_estimate',  # the estimate would overflow (absurd but finite input)
    'internal_error',       # a bug: logged with its exception, the node keeps running
)
WARNING_PERIOD = 5.0  # [s] throttle of the per-message warnings
# The fields of a tip wrench, in the order of TipWrench.wrench. Each must be finite and at most
# MAGNITUDE_LIMIT [N | N m], the bound of every number of the model: a wrench that large is no
# command a real arm gets, and within it J^T w stays finite (J's entries are lengths of a
# chain whose numbers are bounded alike), while 1e308 overflows it and every joint state
# would be dropped.
WRENCH_FIELDS = tuple(f'wrench.{part}.{axis}' for part in ('force', 'torque')
                      for axis in 'xyz')
# Diagnostics warn when this share of a period's inputs (or more) restarted differentiation.
RESET_SHARE_WARNING = 0.25
# Diagnostic levels, as diagnostic_msgs/DiagnosticStatus numbers them.
OK, WARN, ERROR = 0, 1, 2
_INDEX_CACHE_SIZE = 64  # distinct JointState.name tuples remembered per configuration


def joint_index(names: tuple, joint_names: tuple, other_joints: bool):
    """
    Return where each model joint is in a message's ``names``, or why the names do not do.

    :param names: the joint names of a message.
    :param joint_names: the model's joints, in model order.
    :param other_joints: whether names that are not the model's are allowed (and ignored).
    :return: an intp array (model order -> position in the message), or ``(reason, detail)``
        with a reason of :data:`DROP_REASONS` or :data:`TRAJECTORY_DROP_REASONS`.
    """
    positions = {}
    for position, name in enumerate(names):
        positions.setdefault(name, position)
    if len(positions) != len(names):
        seen = set()
        duplicates = sorted({name for name in names if name in seen or seen.add(name)})
        return 'duplicate_names', f'duplicate joint names: {", ".join(duplicates)}'
    if not other_joints:
        unknown = [name for name in names if name not in joint_names]
        if unknown:
            return 'unknown_joint', (f'joints the model does not have: {", ".join(unknown)} '
                                     f'(the model: {", ".join(joint_names)})')
    missing = [name for name in joint_names if name not in positions]
    if missing:
        # The names that did arrive show a mismatch (a prefix, another robot) at a glance.
        return 'missing_joint', (f'missing model joints: {", ".join(missing)}; the message '
                                 f'names: {", ".join(names) or "none"}')
    return np.array([positions[name] for name in joint_names], dtype=np.intp)


def remember_index(cache: Dict[tuple, Any], size: int, names: tuple, joint_names: tuple,
                   other_joints: bool):
    """
    Return :func:`joint_index` of ``names`` and keep it in ``cache`` (emptied at ``size``).

    The callers look ``names`` up in ``cache`` themselves first: a hit costs one dict lookup.
    """
    if len(cache) >= size:
        cache.clear()
    result = cache[names] = joint_index(names, joint_names, other_joints)
    return result


def _views(buffers: Sequence, dof: int):
    views = [np.frombuffer(buffer, dtype=np.float64) for buffer in buffers]
    for view in views:
        if view.shape != (dof,):
            raise ValueError(f'output buffers must hold {dof} float64 values, got {view.shape}')
    return views


class JointStep:
    """
    One configuration's per-message computation: by-name lookup, checks, tau, saturation.

    After :meth:`compute` accepted a message, the output buffers hold the positions and
    velocities used and the efforts; :attr:`reset` says whether differentiation restarted and
    :attr:`saturated` flags the clipped joints (None when nothing was clipped).
    """

    def __init__(self, model: RobotModel, options: Mapping[str, Any], position, velocity,
                 effort, command):
        """
        Prepare the step and load its compiled kernels.

        :param model: the robot.
        :param options: the checked node options
            (:data:`inverse_dynamics.node.options.NODE_OPTIONS`).
        :param position: output buffer (float64, ``dof`` long) for the positions used.
        :param velocity: output buffer for the velocities used.
        :param effort: output buffer for the efforts.
        :param command: a second output buffer for the efforts (``effort_commands``): the
            same, but without M qdd of a differentiated qdd unless the option
            ``command_measured_acceleration`` is true.
        :raises ValueError: if a buffer has the wrong size.
        """
        dof = model.dof
        self.model = model
        self.joint_names = model.joint_names
        self.velocity_source = options['velocity_source']
        self.differentiate_acceleration = (options['acceleration_source'] == 'differentiate'
                                           and options['include_inertia']
                                           and self.velocity_source != 'zero')
        # effort_commands leave the measured acceleration's M qdd out unless asked: as a
        # command it is positive feedback on acceleration (see the option's description).
        self.command_acceleration = options['command_measured_acceleration']
        # Only differentiation needs the header stamps; otherwise they are just copied.
        self.differentiating = (self.velocity_source == 'differentiate'
                                or self.differentiate_acceleration)
        self.include_coriolis = options['include_coriolis']
        self.include_gravity = options['include_gravity']
        self.include_friction = options['include_friction']
        self.prepared = prepare(model)
        self.clipped = np.zeros(dof, dtype=bool)
        self.command_clipped = np.zeros(dof, dtype=bool)
        self.zeros = np.zeros(dof)
        self.saturated = None
        self.reset = None
        self.index = None  # where the model joints are in the last message checked
        self._index_cache: Dict[tuple, Any] = {}
        self.q, self.qd, self.effort, self.command = _views(
            (position, velocity, effort, command), dof)
        if self.velocity_source == 'zero':
            self.qd[:] = 0.0  # the buffers may have served another configuration
        # Load the compiled kernels now rather than on the first message of a control loop
        # (with the argument types the messages bring: array.array buffers, intp indices).
        gather_finite(position, np.arange(dof, dtype=np.intp), self.q)
        self.prepared.saturated_inverse_dynamics(self.zeros, self.zeros, self.zeros, self.zeros,
                                                 self.effort, self.clipped)

    def compute(self, message, differentiator: Differentiator, wrench=None):
        """
        Fill the output buffers from ``message``.

        :param message: a ``sensor_msgs/JointState`` (or any object with its fields).
        :param differentiator: the node's differentiator for this model; it is advanced only
            when the message is accepted.
        :param wrench: None, or a :class:`TipWrench` in force, whose J^T w is added.
        :return: None if accepted, else ``(reason, detail)`` with a reason of
            :data:`DROP_REASONS`.
        """
        names = tuple(message.name)
        index = self._index_cache.get(names)
        if index is None:
            index = remember_index(self._index_cache, _INDEX_CACHE_SIZE, names,
                                   self.joint_names, other_joints=True)
        if index.__class__ is tuple:
            return index
        count = len(names)
        position = message.position
        velocity = message.velocity
        if len(position) != count:
            return 'length_mismatch', f'{len(position)} positions for {count} names'
        if len(velocity) != count and len(velocity):
            return 'length_mismatch', f'{len(velocity)} velocities for {count} names'
        self.index = index
        q = self.q
        qd = self.qd
        # One compiled call per step: a control loop meets this code with cold caches, where
        # every extra numpy call costs microseconds.
        if not gather_finite(position, index, q):
            return 'non_finite', f'non-finite position: {q.tolist()}'
        source = self.velocity_source
        if source == 'message':
            if not count or not len(velocity):
                return 'missing_velocity', 'empty velocity (velocity_source is message)'
            if not gather_finite(velocity, index, qd):
                return 'non_finite', f'non-finite velocity: {qd.tolist()}'
        if self.differentiating:
            stamp = message.header.stamp
            self.reset = differentiator.step(stamp.sec * 1_000_000_000 + stamp.nanosec)
        velocity_valid = True
        if source == 'differentiate':
            np.copyto(qd, differentiator.velocity(q))
            velocity_valid = differentiator.velocity_ready
            if not np.isfinite(qd).all():  # finite positions can still differ by > 1e308
                return 'non_finite', f'non-finite differentiated velocity: {qd.tolist()}'
        if self.differentiate_acceleration:
            qdd = differentiator.acceleration(qd, velocity_valid)
        else:
            qdd = self.zeros
        rigid_qd = qd if self.include_coriolis else self.zeros
        friction_qd = qd if self.include_friction else self.zeros
        if wrench is None:
            clipped = self.prepared.saturated_inverse_dynamics(
                q, rigid_qd, qdd, friction_qd, self.effort, self.clipped, self.include_gravity)
        else:
            clipped = self.prepared.saturated_inverse_dynamics_wrench(
                q, rigid_qd, qdd, friction_qd, wrench.wrench, wrench.in_tip_axes, self.effort,
                self.clipped, self.include_gravity)
        if clipped < 0:
            return 'non_finite_effort', f'efforts overflowed: {self.effort.tolist()}'
        if qdd is self.zeros or self.command_acceleration:
            np.copyto(self.command, self.effort)
        else:
            # The same efforts without M qdd: one more Newton-Euler pass (a microsecond).
            if wrench is None:
                command_clipped = self.prepared.saturated_inverse_dynamics(
                    q, rigid_qd, self.zeros, friction_qd, self.command, self.command_clipped,
                    self.include_gravity)
            else:
                command_clipped = self.prepared.saturated_inverse_dynamics_wrench(
                    q, rigid_qd, self.zeros, friction_qd, wrench.wrench, wrench.in_tip_axes,
                    self.command, self.command_clipped, self.include_gravity)
            if command_clipped < 0:
                return 'non_finite_effort', f'efforts overflowed: {self.command.tolist()}'
            if command_clipped > 0:
                self.clipped |= self.command_clipped
                clipped += command_clipped
        self.saturated = self.clipped if clipped else None
        if self.differentiating:
            differentiator.commit()
        return None


def next_differentiator(differentiator: Optional[Differentiator], old, new):
    """
    Return the differentiator to use after a configuration change from ``old`` to ``new``.

    A new model, velocity or acceleration source, or inertia switch restarts differentiation
    (the old samples mean something else now); a new filter or gap limit applies to the
    running one.

    :param differentiator: the one in use (None: none yet).
    :param old: the previous :class:`~inverse_dynamics.node.configuration.Configuration` (or None).
    :param new: the new configuration.
    :return: a differentiator for ``new`` (None while it has no model).
    """
    options, model = new.options, new.model
    restart = (
        differentiator is None or old is None or old.model is None or model is None
        or old.model.joint_names != model.joint_names
        or any(old.options[name] != options[name]
               for name in ('velocity_source', 'acceleration_source', 'include_inertia')))
    if model is not None and restart:
        return Differentiator(model.dof, options['acceleration_filter_hz'],
                              options['max_stamp_gap'])
    if differentiator is not None:
        differentiator.configure(options['acceleration_filter_hz'], options['max_stamp_gap'])
    return differentiator


class ObserverStep:
    """
    The external-torque observer on the node's accepted messages, and its collision detector.

    After :meth:`compute` took a message, the output buffer holds r (one per model joint) and
    :meth:`compute_wrench` gives the wrench at the wrench frame that explains it;
    :attr:`restart` says whether the observer started over at that message, :attr:`change`
    whether a collision started or ended. The observer and the detector outlive a configuration
    whose dynamics are the same (the ``previous`` step's are kept), so that a new threshold or
    gain keeps the estimate.
    """

    def __init__(self, model: RobotModel, options: Mapping[str, Any], torques,
                 previous: Optional['ObserverStep'] = None):
        """
        Prepare the observer for ``model`` (or keep ``previous``'s when the dynamics agree).

        :param model: the robot.
        :param options: the checked node options.
        :param torques: output buffer (float64, ``dof`` long) for r.
        :param previous: the step of the configuration before, if any.
        """
        dof = model.dof
        same = previous is not None and previous.same_dynamics(model)
        if same:
            self.observer = previous.observer
            self.observer.gain = options['observer_gain']
            self.observer.max_gap = options['max_stamp_gap']
            self.detector = previous.detector
            self.detector.configure(model.collision_thresholds, options['collision_hold'])
        else:
            self.observer = MomentumObserver(model, options['observer_gain'],
                                             options['max_stamp_gap'])
            self.detector = CollisionDetector(model.joint_names, model.collision_thresholds,
                                              options['collision_hold'])
        self.model = model
        self.packed = prepare(model).packed
        self.gravity = model.gravity
        self.frame = check_wrench_frame(model, options['wrench_frame'], model.source)
        found = model.frames[self.frame]
        self.frame_joint = found.joint
        self.placement = frame_placement(found)
        self.effort = np.zeros(dof)
        (self.torques,) = _views((torques,), dof)
        np.copyto(self.torques, self.observer.external_torques)
        self.wrench = np.zeros(6)
        self.restart = None
        self.change = None
        # Load the compiled kernels now rather than on the first message.
        _frame_wrench(self.packed, self.effort, self.frame_joint, self.placement, True,
                      self.effort, DEFAULT_DAMPING, self.wrench)

    def same_dynamics(self, model: RobotModel) -> bool:
        """Return whether ``model`` has the dynamics of this step's (thresholds may differ)."""
        return (model.joint_names == self.model.joint_names
                and np.array_equal(prepare(model).packed, self.packed)
                and np.array_equal(model.gravity, self.gravity))

    def compute(self, message, index, q, qd) -> Optional[tuple]:
        """
        Advance the observer by one accepted message.

        :param message: the ``sensor_msgs/JointState`` whose efforts to read.
        :param index: where the model joints are in it (:attr:`JointStep.index`).
        :param q: the positions the node used [rad | m].
        :param qd: the velocities the node used [rad/s | m/s].
        :return: None when r was updated, else ``(reason, detail)`` with a reason of
            :data:`OBSERVER_SKIP_REASONS` (nothing changes then).
        """
        effort = message.effort
        count = len(effort)
        if count != len(message.name):
            if not count:
                return 'missing_effort', 'no efforts in the message'
            return 'effort_length', f'{count} efforts for {len(message.name)} names'
        if not gather_finite(effort, index, self.effort):
            return 'non_finite_effort', f'non-finite effort: {self.effort.tolist()}'
        stamp = message.header.stamp
        stamp_ns = stamp.sec * 1_000_000_000 + stamp.nanosec
        observer = self.observer
        if not observer.advance(stamp_ns, q, qd, self.effort):
            return 'non_finite_estimate', 'the estimate overflowed (absurd efforts or state)'
        torques = observer.external_torques
        np.copyto(self.torques, torques)
        self.restart = observer.restart
        self.change = self.detector.update(stamp_ns, torques)
        return None

    def compute_wrench(self, q) -> np.ndarray:
        """
        Return the wrench at the wrench frame that explains the last r (asked for when needed).

        :param q: the positions of the last message taken [rad | m].
        :return: (force [N], torque [N m]) in the frame's axes, an array owned by the step; zero
            if it would overflow (r near 1e308), never infinite.
        """
        if not _frame_wrench(self.packed, q, self.frame_joint, self.placement, True,
                             self.observer.external_torques, DEFAULT_DAMPING, self.wrench):
            self.wrench[:] = 0.0
        return self.wrench

    def reset(self) -> bool:
        """Start the observer over; return whether a collision was going on (it ends)."""
        active = self.detector.active
        self.observer.reset()
        self.detector.reset()
        self.torques[:] = 0.0
        return active


class TipWrench:
    """
    The latest commanded tip wrench: in which axes, and until when it counts.

    The wrench is what the last link exerts on its environment at its joint frame's origin;
    its axes are named by a frame of the model: the last joint's (or empty), a frame fixed to
    the last link (a URDF link folded into it), or one fixed to the base (``base``, the URDF's
    base link). A wrench that is not renewed within the timeout stops counting.
    """

    def __init__(self):
        """Start with no wrench."""
        self.wrench = np.zeros(6)
        self.in_tip_axes = True
        self.frame = ''
        self.received_at = None  # monotonic [s]

    def take(self, model: Optional[RobotModel], message, now: float) -> Optional[str]:
        """
        Take a new wrench; return why it is refused, or None.

        :param model: the model in use (its frames name the axes; None: none yet).
        :param message: a ``geometry_msgs/WrenchStamped`` (or an object with its fields):
            ``wrench.force`` [N], ``wrench.torque`` [N m], in ``header.frame_id``'s axes.
        :param now: the monotonic time of reception [s].
        :return: None if accepted (the previous wrench is replaced), else the reason.
        """
        if model is None:
            return 'no robot model yet'
        force, torque, frame = message.wrench.force, message.wrench.torque, message.header.frame_id
        values = (force.x, force.y, force.z, torque.x, torque.y, torque.z)
        try:
            wrench = np.array([check_number(value, field, limit=MAGNITUDE_LIMIT)
                               for field, value in zip(WRENCH_FIELDS, values)])
        except ConfigError as error:
            return str(error)
        name = frame or model.joint_names[-1]
        found = model.frames.get(name)
        last = model.dof - 1
        if found is None or found.joint not in (-1, last):
            usable = [key for key, value in model.frames.items() if value.joint in (-1, last)]
            return (f'frame {name!r} is neither fixed to the last link nor to the base (one of '
                    f'{", ".join(usable)})')
        rotation = found.rotation
        self.wrench = np.concatenate([rotation @ wrench[:3], rotation @ wrench[3:]])
        self.in_tip_axes = found.joint == last
        self.frame = name
        self.received_at = now
        return None

    def active(self, now: float, timeout: float) -> bool:
        """Return whether the wrench counts at ``now`` (``timeout`` [s], 0: never expires)."""
        if self.received_at is None:
            return False
        return timeout == 0.0 or now - self.received_at <= timeout


class InputWatchdog:
    """Whether the joint states went stale: none accepted for longer than the timeout."""

    def __init__(self, now: float):
        """Start watching at ``now`` (monotonic [s])."""
        self.last_accepted = now
        self.stale = False
        self.episodes = 0  # how often the input went stale

    def accepted(self, now: float):
        """Note an accepted joint state."""
        self.last_accepted = now
        self.stale = False

    def check(self, now: float, timeout: float) -> bool:
        """Return true once when the input has just gone stale (``timeout`` [s], 0: off)."""
        if timeout == 0.0 or self.stale or now - self.last_accepted <= timeout:
            return False
        self.stale = True
        self.episodes += 1
        return True


class Throttle:
    """
    At most one warning per period: the event that opens a period, with a count of the others.

    The warning of an event is formatted only when it is due: a flood of bad messages at 1 kHz
    must not pay for text that is then thrown away.
    """

    def __init__(self, period: float = WARNING_PERIOD):
        """Start with a warning due at once; ``period`` [s] between two warnings."""
        self.period = period
        self._log_after = 0.0  # monotonic time from which the next warning may be logged
        self._held: Dict[str, int] = {}  # what happened since the last warning, by kind

    def warning(self, kind: str, text) -> Optional[str]:
        """
        Count an event of ``kind``; return its warning if one is due, else None.

        :param kind: what happened, as the count of held-back events names it.
        :param text: a function of no arguments that returns the event's line.
        :return: the line, with the events held back since the last one, or None.
        """
        self._held[kind] = self._held.get(kind, 0) + 1
        now = time.monotonic()
        if now < self._log_after:
            return None
        self._log_after = now + self.period
        held, self._held = self._held, {}
        held[kind] -= 1
        others = ', '.join(f'{name} {count}' for name, count in held.items() if count)
        summary = f'; also since the last warning: {others}' if others else ''
        return f'{text()}{summary} (at most one warning per {self.period:g} s; totals on ' \
               '/diagnostics)'


class Statistics:
    """
    The node's counters across configurations, its warning throttle and diagnostic values.

    Totals (:attr:`drops`, :attr:`resets`, :attr:`saturations`, :attr:`received`,
    :attr:`published`) only grow; the diagnostics period restarts at each :meth:`report`. The
    per-message warnings (drops, stamp faults, saturation) share one :class:`Throttle`: at most
    one line per :data:`WARNING_PERIOD`, which also counts what was held back since the last
    one. Rejected payloads and tip wrenches share another, so that a flood of bad joint states
    cannot hide them, nor they the joint states' warnings.
    """

    def __init__(self):
        """Start with every count at zero."""
        self.drops = dict.fromkeys(DROP_REASONS, 0)
        self.resets = dict.fromkeys(RESET_REASONS, 0)
        self.saturations: Dict[str, int] = {}
        self.descriptions = {'accepted': 0, 'rejected': 0}
        self.payloads = {'accepted': 0, 'rejected': 0}  # on the payload topic
        self.wrenches = {'accepted': 0, 'rejected': 0, 'expired': 0}
        self.trajectory_drops = dict.fromkeys(TRAJECTORY_DROP_REASONS, 0)
        self.trajectories = {'received': 0, 'published': 0, 'missing_acceleration': 0,
                             'saturated_efforts': 0}
        self.observer_skips = dict.fromkeys(OBSERVER_SKIP_REASONS, 0)
        self.observer_restarts = dict.fromkeys(RESET_REASONS, 0)
        self.estimates = 0  # external_torques published
        self.received = 0
        self.published = 0
        self.last_drop: Optional[tuple] = None  # (reason, detail) of the latest dropped input
        self._messages = Throttle()
        self._commands = Throttle()  # the payload and tip_wrench topics
        self._new_period(time.monotonic())

    def _new_period(self, now: float):
        self.period = {'start': now, 'received': 0, 'published': 0, 'dropped': 0,
                       'saturated': 0, 'resets': 0, 'compute_ns': 0, 'compute_max_ns': 0,
                       'drop_reasons': {}, 'last_drop': '', 'largest_external': 0.0}

    def _warning(self, kind: str, text) -> Optional[str]:
        """Count a per-message event of ``kind``; return its warning if one is due."""
        return self._messages.warning(kind, text)

    def reject_payload(self, reason: str) -> Optional[str]:
        """Count a payload refused on the payload topic; return the error to log, if due."""
        self.payloads['rejected'] += 1
        return self._commands.warning('payloads rejected', lambda: (
            f'payload rejected (keeping the previous one): {reason}'))

    def reject_wrench(self, reason: str) -> Optional[str]:
        """Count a refused tip wrench; return the error to log, if due."""
        self.wrenches['rejected'] += 1
        return self._commands.warning('tip wrenches rejected', lambda: (
            f'tip_wrench rejected (keeping the previous one): {reason}'))

    def received_one(self):
        """Count a received message."""
        self.received += 1
        self.period['received'] += 1

    def published_one(self, elapsed_ns: int):
        """Count a published message and the time [ns] its computation took."""
        period = self.period
        self.published += 1
        period['published'] += 1
        period['compute_ns'] += elapsed_ns
        if elapsed_ns > period['compute_max_ns']:
            period['compute_max_ns'] = elapsed_ns

    def drop(self, reason: str, detail: str) -> Optional[str]:
        """
        Count a dropped message.

        :param reason: one of :data:`DROP_REASONS`.
        :param detail: what was wrong with it.
        :return: the warning to log, or None while the throttle holds it back.
        """
        self.drops[reason] += 1
        self._count_period_drop(reason, detail)
        self.last_drop = (reason, detail)
        return self._warning(f'dropped {reason}', lambda: (
            f'dropped a joint_states message ({reason}): {detail}'))

    def drop_trajectory(self, reason: str, detail: str) -> Optional[str]:
        """Count a dropped trajectory; return the warning to log, or None while throttled."""
        self.trajectory_drops[reason] += 1
        self._count_period_drop(f'trajectory {reason}', detail)
        return self._warning(f'dropped trajectories {reason}', lambda: (
            f'dropped a joint_trajectory message ({reason}): {detail}'))

    def _count_period_drop(self, reason: str, detail: str):
        period = self.period
        period['dropped'] += 1
        reasons = period['drop_reasons']
        reasons[reason] = reasons.get(reason, 0) + 1
        period['last_drop'] = detail

    def reset(self, reason: str) -> Optional[str]:
        """Count a differentiation restart (a stamp fault); return the warning, if due."""
        self.resets[reason] += 1
        self.period['resets'] += 1
        return self._warning(f'differentiation restarts ({reason})', lambda: (
            f'header stamps ({reason}): differentiation restarted, the acceleration is 0 for '
            'this message'))

    def skip_observer(self, reason: str, detail: str) -> Optional[str]:
        """Count a message the observer skipped (its efforts still published); return a warning."""
        self.observer_skips[reason] += 1
        return self._warning(f'observer skipped {reason}', lambda: (
            f'external torques: skipped a joint_states message ({reason}): {detail}; its '
            'efforts are published'))

    def observer_restart(self, reason: str) -> Optional[str]:
        """Count an observer restart at a stamp fault; return the warning, if due."""
        self.observer_restarts[reason] += 1
        return self._warning(f'observer restarts ({reason})', lambda: (
            f'header stamps ({reason}): the external-torque observer started over (0 for this '
            'message)'))

    def estimated(self, largest: float):
        """Count a published external-torque estimate whose largest |r| is ``largest``."""
        self.estimates += 1
        if largest > self.period['largest_external']:
            self.period['largest_external'] = largest

    def saturate(self, joint_names, flags: np.ndarray) -> Optional[str]:
        """Count a message whose efforts were clipped at the flagged joints; return a warning."""
        self.period['saturated'] += 1
        joints = [joint_names[i] for i in np.flatnonzero(flags)]
        for name in joints:
            self.saturations[name] = self.saturations.get(name, 0) + 1
        return self._warning('saturated outputs', lambda: (
            f'efforts saturated at the effort limits: {", ".join(joints)}'))

    def report(self, model: Optional[RobotModel], options: Mapping[str, Any],
               gap_limit: Optional[float] = None, stale: bool = False,
               wrench: Optional[TipWrench] = None,
               detector: Optional[CollisionDetector] = None):
        """
        Return the diagnostics of the period that ends now, and start a new period.

        :param model: the model in use (None: none yet).
        :param options: the node options in use.
        :param gap_limit: the differentiator's gap limit in use [s] (None: none).
        :param stale: whether the joint states are stale (``input_timeout``).
        :param wrench: the tip wrench in force (None: none).
        :param detector: the observer's collision detector (None: the observer is off).
        :return: ``(level, message, values)``: :data:`OK`, :data:`WARN` or :data:`ERROR`, a
            summary, and (key, value) string pairs.
        """
        now = time.monotonic()
        period = self.period
        self._new_period(now)
        elapsed = max(now - period['start'], 1e-9)
        published = period['published']
        mean_us = period['compute_ns'] / published / 1e3 if published else 0.0
        if model is None:
            level, message = ERROR, 'no robot model yet (waiting for robot_description)'
        elif stale:
            level = ERROR
            message = (f'stale input: no joint_states accepted for more than '
                       f'{options["input_timeout"]:g} s')
        elif period['dropped'] or period['saturated']:
            level = WARN
            reasons = ', '.join(f'{reason} {count}'
                                for reason, count in period['drop_reasons'].items())
            reasons = f' ({reasons})' if reasons else ''
            message = (f'{period["dropped"]} inputs dropped{reasons}, {period["saturated"]} '
                       'outputs saturated in the last period')
            if period['last_drop']:
                message += f'; the last drop: {period["last_drop"]}'
        elif (period['resets'] > 1
              and period['resets'] >= RESET_SHARE_WARNING * period['received']):
            level = WARN
            message = (f'differentiation restarted on {period["resets"]} of '
                       f'{period["received"]} inputs in the last period, so their acceleration '
                       'is 0: check the header stamps (repeated, backwards or gaps) and '
                       'max_stamp_gap')
        else:
            level, message = OK, 'ok'
        values = [
            ('input_rate_hz', f'{period["received"] / elapsed:.1f}'),
            ('output_rate_hz', f'{published / elapsed:.1f}'),
            ('compute_time_mean_us', f'{mean_us:.1f}'),
            ('compute_time_max_us', f'{period["compute_max_ns"] / 1e3:.1f}'),
            ('messages_received', str(self.received)),
            ('messages_published', str(self.published)),
        ]
        values += [(f'dropped.{reason}', str(count)) for reason, count in self.drops.items()]
        values += [('last_drop', 'none' if self.last_drop is None else
                    f'{self.last_drop[0]}: {self.last_drop[1]}')]
        values += [(f'saturated.{name}', str(self.saturations.get(name, 0)))
                   for name in (model.joint_names if model is not None else ())]
        values += [(f'differentiation_resets.{reason}', str(count))
                   for reason, count in self.resets.items()]
        values += [('stamp_gap_limit_s', 'none' if gap_limit is None else f'{gap_limit:.6g}')]
        values += [('model_joints', ', '.join(model.joint_names) if model is not None else '')]
        payload = None if model is None else model.payload
        values += [('payload.mass', '0' if payload is None else f'{payload.mass:.6g}'),
                   ('payload.frame', '' if payload is None else payload.frame)]
        values += [(f'payload_topic.{key}', str(count)) for key, count in self.payloads.items()]
        values += [('tip_wrench', 'none' if wrench is None else
                    f'{np.round(wrench.wrench, 6).tolist()} in {wrench.frame or "tip"} axes')]
        values += [(f'tip_wrench.{key}', str(count)) for key, count in self.wrenches.items()]
        values += [(f'trajectories.{key}', str(count))
                   for key, count in self.trajectories.items()]
        values += [('external_torques.estimates', str(self.estimates)),
                   ('external_torques.largest_abs', f'{period["largest_external"]:.6g}')]
        values += [(f'external_torques.skipped.{reason}', str(count))
                   for reason, count in self.observer_skips.items()]
        values += [(f'external_torques.restarts.{reason}', str(count))
                   for reason, count in self.observer_restarts.items()]
        last = None if detector is None else detector.current
        values += [('collision', str(detector is not None and detector.active).lower()),
                   ('collisions', '0' if detector is None else str(detector.collisions)),
                   ('last_collision', 'none' if last is None else last.describe())]
        values += [(f'trajectory_dropped.{reason}', str(count))
                   for reason, count in self.trajectory_drops.items()]
        if options['model_source'] == 'robot_description':
            values += [(f'robot_description.{key}', str(count))
                       for key, count in self.descriptions.items()]
        values += [(option.name, str(options[option.name])) for option in NODE_OPTIONS]
        return level, message, values
