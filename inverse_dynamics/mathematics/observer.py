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
External joint torques from the efforts the joints report: a first-order momentum observer.

Legend (SI units): q, qd joint positions [rad | m] and velocities [rad/s | m/s]; tau_m the
efforts the joints report [N m | N] (torque sensors, or motor current x torque constant x gear
ratio); tau_f = viscous qd + coulomb tanh(qd / s) the model's friction; M(q) (with the drives'
armature), C(q, qd), g(q) as in :mod:`inverse_dynamics.mathematics.dynamics`; tau_ext the
efforts of the environment on the arm, M qdd + C qd + g = tau_m - tau_f + tau_ext; a force F on
a frame of the arm gives tau_ext = J^T F. K the per-joint gain [1/s].

The observer (De Luca, Mattone 2005; Haddadin, De Luca, Albu-Schaeffer, "Robot Collisions: A
Survey on Detection, Isolation, and Identification", IEEE T-RO 2017, sec. IV): with the
momentum p = M(q) qd, whose derivative is pd = tau_m - tau_f + C^T qd - g + tau_ext,

    r(t) = K (p(t) - p(0) - integral_0^t (tau_m - tau_f + C^T qd - g + r) ds),

so that rd = K (tau_ext - r): each joint's r follows tau_ext through a first-order lag of time
constant 1 / K, without the joint accelerations. Between two samples it is taken exactly for
the mean external effort over the step, w = (p_k - p_{k-1}) / dt - (beta_k + beta_{k-1}) / 2
with beta = tau_m - tau_f + C^T qd - g (the trapezoidal rule): r_k = r_{k-1} + (1 -
exp(-K dt)) (w - r_{k-1}), stable for any dt and gain. Per sample it costs two passes over the
chain and no matrix: p and dM/dt qd by the forward-mode mass product, C qd + g + tau_f by the
RNEA at qdd = 0, and C^T qd = dM/dt qd - C qd.

The steps come from the sample times with the differentiator's rules
(:class:`~inverse_dynamics.mathematics.differentiation.Differentiator`): a stamp that goes
backwards, repeats, or follows the previous one by more than the gap limit restarts the
observer at that sample (r = 0), and says why. The wrench at a frame that explains r is its
damped least-squares solution of J^T F = r (:func:`external_wrench`). A collision is an r
beyond a joint's threshold (:class:`CollisionDetector`): it lasts until every joint has been
within its threshold for a hold time.
"""

from dataclasses import dataclass
import math
from typing import Optional

from inverse_dynamics.mathematics.compilation import argument_type, register_kernels
from inverse_dynamics.mathematics.differentiation import Differentiator
from inverse_dynamics.mathematics.dynamics import (
    frame_axes, frame_placement, named_frame, prepare)
from inverse_dynamics.mathematics.kernels import _frame_wrench, _observer_step
from inverse_dynamics.mathematics.model import RobotModel
from numba import njit, types
import numpy as np

# Damping of the least-squares wrench [m | 1, as J's rows]: it shrinks the wrench along a
# direction of J whose singular value is s by s^2 / (s^2 + damping^2) (a relative bias of 4e-8
# at s = 0.05), and bounds the gain of r into a singular direction to 1 / (2 damping).
DEFAULT_DAMPING = 1e-5


def check_gain(model: RobotModel, gain, name: str = 'gain') -> np.ndarray:
    """
    Return the observer gain as one value per joint [1/s], or raise ValueError naming it.

    :param model: the robot.
    :param gain: a number, or one number per joint, each finite and > 0.
    :param name: what to call it in messages.
    :return: a new float64 array of shape (dof,).
    """
    values = np.atleast_1d(np.asarray(gain, dtype=object))
    if values.ndim != 1 or len(values) not in (1, model.dof):
        raise ValueError(f'{name}: expected a number or {model.dof} numbers (joints '
                         f'{", ".join(model.joint_names)}), got {gain!r}')
    checked = []
    for value in values:
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                             np.floating)):
            raise ValueError(f'{name}: must be a number [1/s], got {value!r}')
        value = float(value)
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f'{name}: must be finite and > 0 [1/s], got {value!r}')
        checked.append(value)
    return np.array(checked * (model.dof if len(checked) == 1 else 1))


def _state_vector(model: RobotModel, name: str, value) -> np.ndarray:
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f'{name}: expected {model.dof} numbers, got {value!r}') from None
    if array.shape != (model.dof,):
        raise ValueError(f'{name}: expected {model.dof} values for joints '
                         f'{", ".join(model.joint_names)}, got shape {array.shape}')
    if not np.isfinite(array).all():
        raise ValueError(f'{name}: values must be finite, got {array.tolist()}')
    return array


class MomentumObserver:
    """
    The external joint efforts r of a robot, sample by sample, from q, qd and measured efforts.

    ``update(t, q, qd, effort)`` returns r [N m | N] per model joint; ``reset()`` starts over.
    r excludes what the model knows the joints exert: its armature (in M) and its friction
    (taken off the efforts), so the efforts must be what the joints exert on their links.
    """

    def __init__(self, model: RobotModel, gain, max_gap: float = 0.0):
        """
        Start with no sample: the first one starts the observer with r = 0.

        :param model: the robot.
        :param gain: K [1/s]: one number, or one per joint; r follows the external efforts
            with time constant 1 / K.
        :param max_gap: largest step between sample times [s] to integrate across; 0:
            automatic, as the differentiator's (5 times the median step); ``math.inf``: none.
        :raises ValueError: for a gain that is not positive and finite, or a bad max_gap.
        """
        self.model = model
        prepared = prepare(model)
        self._packed, self._gravity, self._shape = prepared.packed, model.gravity, prepared.shape
        self._gain = check_gain(model, gain)
        self._clock = Differentiator(model.dof, 0.0, self._check_gap(max_gap))
        self._state = np.zeros((2, model.dof))
        self._torques = np.zeros(model.dof)
        self._started = False
        self.restart: Optional[str] = None
        self.stamp_ns: Optional[int] = None

    @staticmethod
    def _check_gap(max_gap) -> float:
        if (isinstance(max_gap, bool) or not isinstance(max_gap, (int, float))
                or math.isnan(max_gap) or max_gap < 0.0):
            raise ValueError(f'max_gap: must be a number >= 0 [s] (0: automatic), got '
                             f'{max_gap!r}')
        return float(max_gap)

    @property
    def gain(self) -> np.ndarray:
        """Return K [1/s] per joint (a copy)."""
        return self._gain.copy()

    @gain.setter
    def gain(self, gain):
        """Change K [1/s] (one number or one per joint) from the next sample on; r is kept."""
        self._gain = check_gain(self.model, gain)

    @property
    def max_gap(self) -> Optional[float]:
        """Return the step between sample times [s] beyond which the observer restarts now."""
        return self._clock.gap_limit

    @max_gap.setter
    def max_gap(self, max_gap: float):
        """Change the gap limit [s] (0: automatic, ``math.inf``: none) without restarting."""
        self._clock.configure(0.0, self._check_gap(max_gap))

    @property
    def external_torques(self) -> np.ndarray:
        """Return the latest r [N m | N] per model joint (owned by the observer: copy to keep)."""
        return self._torques

    @property
    def started(self) -> bool:
        """Return whether a sample has been taken since the start or the last reset."""
        return self._started

    def reset(self):
        """Forget every sample: the next one starts the observer again with r = 0."""
        self._started = False
        self._torques[:] = 0.0
        self.restart = None

    def update(self, t, q, qd, effort) -> np.ndarray:
        """
        Take one sample and return the external efforts r.

        :param t: the sample's time [s] (resolved to 1 ns, as header stamps are).
        :param q: joint positions [rad | m], model joint order.
        :param qd: joint velocities [rad/s | m/s].
        :param effort: the efforts the joints exert [N m | N].
        :return: r [N m | N], a new array of shape (dof,); zero at the first sample and
            after a restart, whose reason is then :attr:`restart`.
        :raises ValueError: for a bad time or vector (naming it), or dynamics that overflow.
        """
        if t.__class__ is not float and (isinstance(t, bool) or not isinstance(
                t, (int, float, np.integer, np.floating))) or not math.isfinite(t):
            raise ValueError(f't: must be a finite number [s], got {t!r}')
        # As cheap as the dynamics' own checks: conversion and shape here, finiteness by the
        # kernel, which refuses a non-finite result (and then says which input it was).
        shape = self._shape
        try:
            q = np.ascontiguousarray(q, dtype=np.float64)
            qd = np.ascontiguousarray(qd, dtype=np.float64)
            effort = np.ascontiguousarray(effort, dtype=np.float64)
            usable = q.shape == shape and qd.shape == shape and effort.shape == shape
        except (TypeError, ValueError):
            usable = False
        if not usable:
            q, qd, effort = (_state_vector(self.model, name, value)
                             for name, value in (('q', q), ('qd', qd), ('effort', effort)))
        if not self.advance(int(round(float(t) * 1e9)), q, qd, effort):
            for name, value in (('q', q), ('qd', qd), ('effort', effort)):
                _state_vector(self.model, name, value)
            raise ValueError(f'effort, q, qd: the observer overflowed at t = {t!r} (values too '
                             'large for float64); the sample is ignored')
        return self._torques.copy()

    def advance(self, stamp_ns: int, q, qd, effort) -> bool:
        """
        Take one sample (unchecked: float64 arrays of length dof, finite; the hot path).

        :param stamp_ns: the sample time [ns].
        :param q: joint positions [rad | m].
        :param qd: joint velocities [rad/s | m/s].
        :param effort: the efforts the joints exert [N m | N].
        :return: false if the result would not be finite: then the sample is not taken and
            nothing changes; :attr:`external_torques` holds r otherwise.
        """
        clock = self._clock
        restart = clock.step(stamp_ns)
        dt = clock.dt if self._started and restart is None else 0.0
        if not _observer_step(self._packed, self._gravity, q, qd, effort, self._gain, dt,
                              self._state, self._torques):
            return False
        clock.commit()
        self.restart = restart if self._started else None
        self._started = True
        self.stamp_ns = stamp_ns
        return True


def external_wrench(model: RobotModel, q, external_torques, frame: str = '',
                    axes: str = 'frame', damping: float = DEFAULT_DAMPING) -> np.ndarray:
    """
    Return the wrench at a frame that best explains external joint efforts r.

    The damped least-squares solution of J^T F = r, F = (J J^T + damping^2 E)^-1 J r, J the
    frame's Jacobian (:func:`~inverse_dynamics.mathematics.dynamics.frame_jacobian`): the
    force [N] and torque [N m] that the environment exerts on the arm at the frame's origin,
    when the contact is on that frame's link or beyond. With six independent joints it is
    the wrench itself (to the damping's bias); with fewer, the smallest one that explains r.

    :param model: the robot.
    :param q: joint positions [rad | m].
    :param external_torques: r [N m | N] (a :class:`MomentumObserver`'s).
    :param frame: a frame fixed to a link (a joint's, or a URDF link such as ``tool0``; empty:
        the last joint's); not one fixed to the base.
    :param axes: ``frame`` for the frame's axes, ``base`` for the base's.
    :param damping: > 0 [m | 1]; 0 only where J has full rank.
    :return: (fx, fy, fz, tx, ty, tz) [N, N m].
    :raises ValueError: for an unknown or base-fixed frame, bad axes, vectors or damping, or a
        singular system with damping 0.
    """
    found = named_frame(model, frame)
    if found.joint < 0:
        raise ValueError(f'frame: {frame!r} is fixed to the base: no joint moves it, so no '
                         'wrench there is seen in the joint efforts')
    in_frame_axes = frame_axes(axes)
    if isinstance(damping, bool) or not isinstance(damping, (int, float)) \
            or not (math.isfinite(damping) and damping >= 0.0):
        raise ValueError(f'damping: must be a finite number >= 0, got {damping!r}')
    q = _state_vector(model, 'q', q)
    torques = _state_vector(model, 'external_torques', external_torques)
    wrench = np.empty(6)
    if not _frame_wrench(prepare(model).packed, q, found.joint, frame_placement(found),
                         in_frame_axes, torques, float(damping), wrench):
        if damping == 0.0:
            raise ValueError(f'damping: 0 at a singular configuration of frame {frame!r}: J J^T '
                             'has no inverse; use damping > 0')
        raise ValueError(f'external_torques: the wrench overflowed (values too large for '
                         f'float64): {torques.tolist()}')
    return wrench


@njit(cache=True)
def _beyond(values, limits):
    """
    Return (the joint farthest beyond its limit, or -1, and the largest |value|).

    Farthest: the largest |value| / limit among the joints with 0 < limit < |value|.
    """
    joint = -1
    ratio = 0.0
    largest = 0.0
    for i in range(values.shape[0]):
        magnitude = abs(values[i])
        if magnitude > largest:
            largest = magnitude
        limit = limits[i]
        if 0.0 < limit < magnitude and magnitude / limit > ratio:
            ratio = magnitude / limit
            joint = i
    return joint, largest


@dataclass
class Collision:
    """
    One collision: from the first sample beyond a threshold until all were within for the hold.

    ``joint``, ``value`` [N m | N] and ``time`` [s]: the joint farthest beyond its threshold at
    the first sample, its r, and that sample's time; ``peak_joint`` and ``peak_value``: the
    joint and r farthest beyond its threshold (relative to it) while it lasted; ``end`` [s]: the
    time of the sample that ended it (None while it goes on).
    """

    joint: str
    value: float
    threshold: float
    time: float
    peak_joint: str
    peak_value: float
    end: Optional[float] = None

    def describe(self) -> str:
        """Return it in words: the joint, its external effort, the threshold, the times."""
        text = (f'{self.joint} at {self.value:.4g} (threshold {self.threshold:g}) at '
                f't = {self.time:.6f} s')
        if self.peak_joint != self.joint or self.peak_value != self.value:
            text += f', peak {self.peak_joint} {self.peak_value:.4g}'
        if self.end is not None:
            text += f', over at t = {self.end:.6f} s'
        return text


class CollisionDetector:
    """
    Collisions from external efforts r and per-joint thresholds, sample by sample.

    A collision starts at the first sample where some joint's |r| exceeds its threshold (a
    threshold of 0: that joint never triggers) and ends at the first sample at which every joint
    has been within its threshold for ``hold`` seconds. :meth:`update` says when either happens;
    :attr:`active`, :attr:`current` and :attr:`collisions` hold the state.
    """

    def __init__(self, joint_names, thresholds, hold: float):
        """
        Start with no collision.

        :param joint_names: the joints, in the order of r.
        :param thresholds: one threshold [N m | N] >= 0 per joint (0: never triggers).
        :param hold: [s] >= 0, how long all must be within their thresholds to end one.
        :raises ValueError: naming a bad threshold or hold.
        """
        self.joint_names = tuple(joint_names)
        self.active = False
        self.current: Optional[Collision] = None  # the collision going on, or the last one
        self.collisions = 0
        self.largest = 0.0  # the largest |r| of the last sample
        self._below_since = None
        self.configure(thresholds, hold)

    def configure(self, thresholds, hold: float):
        """Change the thresholds [N m | N] and the hold [s] (a collision going on goes on)."""
        limits = np.array(thresholds, dtype=float).reshape(-1)
        if limits.shape != (len(self.joint_names),) or not np.isfinite(limits).all() \
                or (limits < 0.0).any():
            raise ValueError(f'collision thresholds: expected {len(self.joint_names)} finite '
                             f'numbers >= 0, got {np.asarray(thresholds).tolist()!r}')
        if isinstance(hold, bool) or not isinstance(hold, (int, float)) \
                or not (math.isfinite(hold) and hold >= 0.0):
            raise ValueError(f'collision hold: must be a finite number >= 0 [s], got {hold!r}')
        self.thresholds = limits
        self.hold_ns = float(hold) * 1e9

    def reset(self):
        """End a collision going on without an event (the observer started over)."""
        self.active = False
        self._below_since = None

    def update(self, stamp_ns: int, torques) -> Optional[str]:
        """
        Take one sample of r; return ``started`` or ``ended`` when a collision does, else None.

        :param stamp_ns: the sample time [ns].
        :param torques: r [N m | N], a float64 array in joint order.
        :return: the change at this sample, if any; :attr:`current` describes the collision.
        """
        joint, self.largest = _beyond(torques, self.thresholds)
        if joint >= 0:
            self._below_since = None
            if not self.active:
                self.active = True
                self.collisions += 1
                name, value = self.joint_names[joint], float(torques[joint])
                self.current = Collision(name, value, float(self.thresholds[joint]),
                                         stamp_ns * 1e-9, name, value)
                self._peak = abs(value) / self.thresholds[joint]
                return 'started'
            ratio = abs(torques[joint]) / self.thresholds[joint]
            if ratio > self._peak:
                self._peak = ratio
                self.current.peak_joint = self.joint_names[joint]
                self.current.peak_value = float(torques[joint])
            return None
        if not self.active:
            return None
        if self._below_since is None or stamp_ns < self._below_since:
            self._below_since = stamp_ns
        if stamp_ns - self._below_since >= self.hold_ns:
            self.active = False
            self._below_since = None
            self.current.end = stamp_ns * 1e-9
            return 'ended'
        return None


# Inputs read-only (writable arrays convert), outputs writable: one version each.
_IN = argument_type(1)
_OUT = argument_type(1, writable=True)
register_kernels('observer', {  # the node with external_torques on, torque_profile --observer
    _observer_step: (argument_type(2), _IN, _IN, _IN, _IN, _IN, types.float64,
                     argument_type(2, writable=True), _OUT),
    _frame_wrench: (argument_type(2), _IN, types.intp, argument_type(2), types.boolean, _IN,
                    types.float64, _OUT),
    _beyond: (_IN, _IN),
})
