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
Joint velocities and accelerations by differentiation over header stamps, one sample at a time.

The node's estimator for inputs that carry no accelerations (``sensor_msgs/JointState``):
backward differences, optionally low-passed, restarted at stamp faults. Causal, so it lags; the
legend, the filter and the error bound are in :class:`Differentiator`. Units: s, ns for stamps,
rad and m for positions.
"""

import math
from typing import Optional

from inverse_dynamics.mathematics.compilation import argument_type, register_kernels
from numba import njit, types
import numpy as np

AUTO_GAP_FACTOR = 5.0  # automatic gap limit: this many median stamp steps
_STEP_HISTORY = 32  # stamp steps the median is taken over
_STEPS_BEFORE_LIMIT = 4  # an automatic limit needs this many steps to know the period
_LIMIT_EVERY = 8  # commits between recomputations of the automatic limit


@njit(cache=True)
def _difference(x, previous, value, dt, gain, filtered, out):
    """Write (x - previous) / dt into out, low-passed (value + gain (raw - value)) if filtered."""
    # Compiled: one call per message instead of five numpy operations in np.errstate; finite
    # inputs 1e308 apart overflow to inf silently, and the caller drops a non-finite result.
    for i in range(x.shape[0]):
        raw = (x[i] - previous[i]) / dt
        out[i] = value[i] + gain * (raw - value[i]) if filtered else raw


class _BackwardDifference:
    """dx/dt ~ (x_k - x_{k-1}) / dt, low-passed; zero until two samples exist; staged updates."""

    __slots__ = ('previous', 'value', 'samples', '_previous', '_value', '_samples')

    def __init__(self, dof: int):
        self.previous = np.zeros(dof)
        self.value = np.zeros(dof)
        self.samples = 0
        # The update of the message being processed, kept apart until it is accepted.
        self._previous = np.zeros(dof)
        self._value = np.zeros(dof)
        self._samples = None

    def restart(self) -> np.ndarray:
        self._value[:] = 0.0
        np.copyto(self._previous, self.previous)
        self._samples = 0
        return self._value

    def update(self, x: np.ndarray, dt: Optional[float], time_constant: float) -> np.ndarray:
        np.copyto(self._previous, x)
        if dt is None or self.samples == 0:
            self._value[:] = 0.0
            self._samples = 1
            return self._value
        # The first difference initializes the filter instead of ramping up from zero.
        filtered = self.samples > 1 and time_constant != 0.0
        _difference(x, self.previous, self.value, dt, dt / (dt + time_constant), filtered,
                    self._value)
        self._samples = 2
        return self._value

    def commit(self):
        if self._samples is not None:
            self.previous, self._previous = self._previous, self.previous
            self.value, self._value = self._value, self.value
            self.samples, self._samples = self._samples, None


class Differentiator:
    """
    Joint velocities and accelerations by backward differences over the header stamps.

    v_k = (q_k - q_{k-1}) / dt_k and a_k = (v_k - v_{k-1}) / dt_k, each optionally smoothed by
    the first-order low-pass y_k = y_{k-1} + dt_k / (dt_k + T) (x_k - y_{k-1}), T = 1 / (2 pi
    f_c) (backward-Euler discretization of 1 / (1 + T s)). An estimate is zero until two of its
    inputs exist. A stamp that goes backwards, repeats, or follows the previous one by more than
    the gap limit restarts both. The limit is ``max_gap``, or, when that is 0, automatic:
    :data:`AUTO_GAP_FACTOR` times the median of the last 32 stamp steps, so that a 10 Hz
    source with jittered stamps differentiates and a source that stalls restarts, whatever its
    rate (no limit until four steps have been seen). Backward differences lag by half a
    sample: for a smooth trajectory the acceleration error is about dt / 2 |d3q/dt3|.

    Per sample: :meth:`step`, then :meth:`velocity` and/or :meth:`acceleration`, then
    :meth:`commit` once the sample is accepted; a sample that is not committed (a dropped
    message) leaves no trace.
    """

    def __init__(self, dof: int, cutoff_hz: float = 0.0, max_gap: float = 0.0):
        """
        Start empty.

        :param dof: number of joints.
        :param cutoff_hz: low-pass cut-off frequency [Hz]; 0 disables the filter.
        :param max_gap: largest stamp step [s] to differentiate across; 0: automatic (see
            above); ``math.inf``: no limit.
        """
        self._velocity = _BackwardDifference(dof)
        self._acceleration = _BackwardDifference(dof)
        self._stamp = None
        self._next_stamp = None
        self._steps = np.zeros(_STEP_HISTORY)
        # Load the compiled difference now rather than at the first message of a control loop.
        zero = np.zeros(dof)
        _difference(zero, zero, zero, 1.0, 0.5, True, np.empty(dof))
        self._step_count = 0
        self._auto_limit_ns = None
        self.dt = None
        self.configure(cutoff_hz, max_gap)

    def configure(self, cutoff_hz: float, max_gap: float):
        """
        Change the filter and the gap limit without restarting.

        :param cutoff_hz: low-pass cut-off frequency [Hz]; 0 disables the filter.
        :param max_gap: largest stamp step [s] to differentiate across; 0: automatic;
            ``math.inf``: no limit.
        """
        self._time_constant = 1.0 / (2.0 * math.pi * cutoff_hz) if cutoff_hz > 0.0 else 0.0
        self._automatic = max_gap == 0.0
        self._max_gap_ns = max_gap * 1e9  # a float: any size, inf included

    @property
    def gap_limit(self) -> Optional[float]:
        """Return the stamp step [s] beyond which differentiation restarts now (None: none)."""
        limit = self._auto_limit_ns if self._automatic else self._max_gap_ns
        return None if limit is None or math.isinf(limit) else limit * 1e-9

    def step(self, stamp_ns: int) -> Optional[str]:
        """
        Begin a sample at a header stamp.

        :param stamp_ns: header stamp [ns].
        :return: why differentiation restarts at this sample (``backwards``, ``repeated``,
            ``gap``), or None.
        """
        previous = self._stamp
        self._next_stamp = stamp_ns
        self.dt = None
        if previous is None:
            return None
        step = stamp_ns - previous
        if step < 0:
            return 'backwards'
        if step == 0:
            return 'repeated'
        limit = self._auto_limit_ns if self._automatic else self._max_gap_ns
        if limit is not None and step > limit:
            return 'gap'
        self.dt = step * 1e-9
        return None

    def velocity(self, q: np.ndarray) -> np.ndarray:
        """
        Return the velocity estimate at this sample [rad/s | m/s] (zero at a (re)start).

        :param q: positions at this sample [rad | m].
        :return: an array owned by the differentiator, valid until the next sample.
        """
        return self._velocity.update(q, self.dt, self._time_constant)

    @property
    def velocity_ready(self) -> bool:
        """Return whether :meth:`velocity` had two positions to difference at this sample."""
        return self._velocity._samples == 2

    def acceleration(self, qd: np.ndarray, valid: bool = True) -> np.ndarray:
        """
        Return the acceleration estimate at this sample [rad/s^2 | m/s^2].

        :param qd: velocities at this sample [rad/s | m/s].
        :param valid: false when ``qd`` is not a real velocity yet (a differentiated velocity
            before two positions exist); the acceleration then restarts.
        :return: an array owned by the differentiator, valid until the next sample.
        """
        if not valid:
            return self._acceleration.restart()
        return self._acceleration.update(qd, self.dt, self._time_constant)

    def commit(self):
        """Accept the current sample: it becomes the one the next sample differences against."""
        if self._stamp is not None and self._next_stamp > self._stamp:
            # Gaps count too, so that the limit follows a source that slows down for good.
            self._steps[self._step_count % _STEP_HISTORY] = self._next_stamp - self._stamp
            self._step_count += 1
            if (self._step_count == _STEPS_BEFORE_LIMIT
                    or self._step_count % _LIMIT_EVERY == 0):
                self._auto_limit_ns = AUTO_GAP_FACTOR * _median(
                    self._steps[:min(self._step_count, _STEP_HISTORY)].tolist())
        self._stamp = self._next_stamp
        self._velocity.commit()
        self._acceleration.commit()


def _median(values: list) -> float:
    """Return the median of a few numbers as np.median does (a tenth of its time for 32)."""
    ordered = sorted(values)
    middle = len(ordered) // 2
    return ordered[middle] if len(ordered) % 2 else (ordered[middle - 1] + ordered[middle]) / 2


# The node's differences (joint states): inputs read-only, the output writable.
register_kernels('joint states', {_difference: (
    argument_type(1), argument_type(1), argument_type(1), types.float64, types.float64,
    types.boolean, argument_type(1, writable=True))})
