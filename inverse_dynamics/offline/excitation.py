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
Excitation trajectories for identification: finite Fourier series within the joint limits.

The trajectory (:func:`excitation_trajectory`) is a band-limited Fourier series per joint
(Swevers, Ganseman, Tukel, De Schutter, Van Brussel 1997), periodic, at rest at the start and
end of each period, scaled into position and velocity limits [rad | m, rad/s | m/s], with
coefficients chosen to make the stacked regressor of :mod:`inverse_dynamics.offline.identification`
well conditioned.
"""

from dataclasses import dataclass
import math
from typing import Dict, Optional, Tuple

from inverse_dynamics.mathematics.model import ConfigError, RobotModel
from inverse_dynamics.mathematics.regressor import parameter_count, torque_regressor_batch
from inverse_dynamics.offline.identification import _scipy, RANK_TOLERANCE, ZERO_COLUMN
import numpy as np


DEFAULT_HARMONICS = 5
LONGEST_PERIOD = 10.0  # [s]: the base frequency is at least 0.1 Hz
LIMIT_MARGIN = 0.9  # the trajectory uses this share of the position range and velocity limit
DEFAULT_LIMITS = {'revolute': (-1.0, 1.0, 2.0), 'prismatic': (-0.1, 0.1, 0.2)}


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Per joint position limits ``lower``, ``upper`` [rad | m] and ``velocity`` [rad/s | m/s]."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    sources: Tuple[str, ...]  # where each joint's limits came from


def default_limits(model: RobotModel, known: Optional[Dict[str, Tuple[float, float, float]]]
                   = None, source: str = '') -> JointLimits:
    """
    Return joint limits: ``known`` ones where given, else :data:`DEFAULT_LIMITS`.

    The defaults are +-1 rad and 2 rad/s for a revolute joint, +-0.1 m and 0.2 m/s for a
    prismatic one, around zero.

    :param model: the robot.
    :param known: joint name -> (lower, upper, velocity); None entries take the default.
    :param source: what to call the known limits' origin (a file name).
    :return: the limits.
    """
    known = known or {}
    rows, sources = [], []
    for joint in model.joints:
        default = DEFAULT_LIMITS[joint.joint_type]
        given = known.get(joint.name, (None, None, None))
        rows.append([default[place] if value is None else value
                     for place, value in enumerate(given)])
        sources.append(source if joint.name in known and None not in given else
                       'default' if joint.name not in known else f'{source} and default')
    rows = np.array(rows, dtype=float)
    for joint, (lower, upper, velocity) in zip(model.joints, rows):
        if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
            raise ConfigError(f'{source or "limits"}: {joint.name}: the position limits must be '
                              f'finite with lower < upper, got {float(lower)!r}, '
                              f'{float(upper)!r}')
        if not (math.isfinite(velocity) and velocity > 0.0):
            raise ConfigError(f'{source or "limits"}: {joint.name}: the velocity limit must be '
                              f'finite and > 0, got {float(velocity)!r}')
    return JointLimits(lower=rows[:, 0], upper=rows[:, 1], velocity=rows[:, 2],
                       sources=tuple(sources))


@dataclass(frozen=True, eq=False)
class Excitation:
    """
    A periodic excitation trajectory and how well it conditions the regressor.

    ``time`` [s]; ``position``, ``velocity``, ``acceleration`` (samples, N) [rad, rad/s,
    rad/s^2 | m, m/s, m/s^2]; ``period`` [s] and ``harmonics``; ``sine``, ``cosine``
    (N x harmonics) the velocity's Fourier coefficients a_il, b_il [rad/s | m/s] and
    ``offset`` (N) [rad | m]; ``condition_number`` of the stacked regressor (unit-norm
    columns) over one period, and ``initial_condition_number`` before the optimization.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    period: float
    harmonics: int
    sine: np.ndarray
    cosine: np.ndarray
    offset: np.ndarray
    condition_number: float
    initial_condition_number: float
    rank: int


def fourier_trajectory(time, sine, cosine, offset, period: float):
    """
    Return q, qd, qdd of the Fourier series (Swevers et al. 1997) at ``time``.

    qd_i(t) = sum_l a_il cos(l w t) + b_il sin(l w t), w = 2 pi / period, and its integral
    q_i = offset_i + sum_l (a_il sin(l w t) - b_il cos(l w t)) / (l w) and derivative.

    :param time: [s], shape (samples,).
    :param sine: a_il (N x L) [rad/s | m/s].
    :param cosine: b_il (N x L) [rad/s | m/s].
    :param offset: (N,) [rad | m].
    :param period: [s].
    :return: (q, qd, qdd), each of shape (samples, N).
    """
    time = np.asarray(time, dtype=float)
    harmonics = np.arange(1, sine.shape[1] + 1)
    frequency = 2.0 * math.pi / period * harmonics  # (L,)
    angle = time[:, None] * frequency  # (samples, L)
    sin, cos = np.sin(angle), np.cos(angle)
    position = offset + (sin / frequency) @ sine.T - (cos / frequency) @ cosine.T
    velocity = cos @ sine.T + sin @ cosine.T
    acceleration = (-sin * frequency) @ sine.T + (cos * frequency) @ cosine.T
    return position, velocity, acceleration


def _shaped(free: np.ndarray, dof: int, harmonics: int):
    """Return (sine, cosine) with rest at t = 0: sum_l a_il = 0 and sum_l l b_il = 0."""
    coefficients = free.reshape(2, dof, harmonics - 1)
    sine = np.concatenate([-coefficients[0].sum(axis=1, keepdims=True), coefficients[0]],
                          axis=1)
    weights = np.arange(2, harmonics + 1)
    cosine = np.concatenate([-(coefficients[1] * weights).sum(axis=1, keepdims=True),
                             coefficients[1]], axis=1)
    return sine, cosine


def _fitted_to_limits(sine, cosine, period, limits: JointLimits, grid):
    """Return (sine, cosine, offset) scaled and shifted into the limits (with the margin)."""
    position, velocity, _ = fourier_trajectory(grid, sine, cosine, np.zeros(len(sine)), period)
    low, high = position.min(axis=0), position.max(axis=0)
    span = np.maximum(high - low, 1e-300)
    speed = np.maximum(np.abs(velocity).max(axis=0), 1e-300)
    factor = LIMIT_MARGIN * np.minimum((limits.upper - limits.lower) / span,
                                       limits.velocity / speed)
    centre = 0.5 * (limits.upper + limits.lower)
    offset = centre - factor * 0.5 * (low + high)
    return sine * factor[:, None], cosine * factor[:, None], offset


def _conditioning(model: RobotModel, time, sine, cosine, offset, period, rank=None):
    """Return (condition number, rank) of the unit-norm stacked regressor at ``time``."""
    q, qd, qdd = fourier_trajectory(time, sine, cosine, offset, period)
    stacked = torque_regressor_batch(model, q, qd, qdd).reshape(-1, parameter_count(model))
    norms = np.linalg.norm(stacked, axis=0)
    acting = norms > ZERO_COLUMN * norms.max()
    unit = stacked[:, acting] / norms[acting]
    singular = np.sqrt(np.maximum(np.linalg.eigvalsh(unit.T @ unit)[::-1], 0.0))
    if rank is None:
        rank = int(np.count_nonzero(singular > RANK_TOLERANCE * singular[0]))
    if singular[rank - 1] <= 0.0:
        return math.inf, rank
    return float(singular[0] / singular[rank - 1]), rank


def excitation_trajectory(model: RobotModel, duration: float, rate: float,
                          limits: JointLimits, harmonics: int = DEFAULT_HARMONICS,
                          seed: int = 0, evaluations: int = 300) -> Excitation:
    """
    Return a band-limited periodic trajectory that keeps the regressor well conditioned.

    Each joint follows a Fourier series of ``harmonics`` harmonics of the base frequency
    1 / period (Swevers, Ganseman, Tukel, De Schutter, Van Brussel 1997), period = the
    duration split into whole periods of at most :data:`LONGEST_PERIOD`. It starts and ends
    every period at rest (qd = qdd = 0: sum_l a_il = 0, sum_l l b_il = 0), and is scaled and
    shifted to use :data:`LIMIT_MARGIN` of each joint's position range and velocity limit.
    The coefficients minimize the condition number of the stacked regressor (all parameters,
    unit-norm columns, 200 samples of one period): the best of 20 random draws, improved by
    Powell's method (scipy) within ``evaluations`` evaluations. Collisions are not checked.

    :param model: the robot (its kinematics and gravity).
    :param duration: [s], > 0.
    :param rate: samples per second [Hz], > 0.
    :param limits: the joints' limits.
    :param harmonics: L >= 2.
    :param seed: of the random draws (the result is reproducible).
    :param evaluations: the optimizer's budget (0: the best random draw).
    :return: the :class:`Excitation`.
    """
    scipy = _scipy()
    periods = max(1, math.ceil(duration / LONGEST_PERIOD - 1e-9))
    period = duration / periods
    grid = np.linspace(0.0, period, 4001)  # for the extremes of up to ~10 harmonics
    samples = np.linspace(0.0, period, 200, endpoint=False)
    dof = model.dof
    rng = np.random.default_rng(seed)

    def cost(free, rank=None):
        sine, cosine = _shaped(free, dof, harmonics)
        sine, cosine, offset = _fitted_to_limits(sine, cosine, period, limits, grid)
        return _conditioning(model, samples, sine, cosine, offset, period, rank)

    draws = [rng.normal(size=2 * dof * (harmonics - 1)) / np.tile(
        np.arange(2, harmonics + 1), 2 * dof) for _ in range(20)]
    rank = max(cost(draw)[1] for draw in draws)
    values = [cost(draw, rank)[0] for draw in draws]
    best = draws[int(np.argmin(values))]
    initial = float(min(values))
    if evaluations > 0:
        result = scipy.optimize.minimize(
            lambda free: math.log(cost(free, rank)[0]), best, method='Powell',
            options={'maxfev': evaluations, 'xtol': 1e-3, 'ftol': 1e-4})
        if result.fun < math.log(initial):
            best = result.x
    sine, cosine = _shaped(best, dof, harmonics)
    sine, cosine, offset = _fitted_to_limits(sine, cosine, period, limits, grid)
    condition = cost(best, rank)[0]
    time = np.arange(int(math.floor(duration * rate + 1e-9)) + 1) / rate
    position, velocity, acceleration = fourier_trajectory(time, sine, cosine, offset, period)
    return Excitation(time=time, position=position, velocity=velocity,
                      acceleration=acceleration, period=period, harmonics=harmonics,
                      sine=sine, cosine=cosine, offset=offset, condition_number=condition,
                      initial_condition_number=initial, rank=rank)
