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
Identification of a serial arm's dynamic parameters from recorded motion and efforts.

Legend (SI units): N joints, K samples, P = 13 N parameters pi in the order of
:func:`inverse_dynamics.mathematics.regressor.parameter_names` (per link [m, m cx, m cy, m cz, Ixx,
    Ixy,
Iyy, Ixz, Iyz, Izz] [kg, kg m, kg m^2] about the joint-frame origin, in the joint frame; then
per joint [armature, viscous, coulomb] [kg m^2 | kg, N m s/rad | N s/m, N m | N]); Y the
regressor with tau = Y(q, qd, qdd) pi (Atkeson, An, Hollerbach 1986), stacked over the samples
into W (K N x P); tau the measured efforts [N m | N].

The steps, each a function here:

1. **Compression** (:func:`regression_data`): W is never kept. Per joint j, the rows of
   [W_j, tau_j] are reduced block by block to the upper-triangular R_j of their QR
   factorization, so that ||W_j pi - tau_j||^2 = ||R_j [pi; -1]||^2 for every pi: 20 000
   samples of a 6-joint arm become six 79 x 79 matrices, and every later step costs
   microseconds.
2. **Base parameters** (:func:`base_parameters`; Gautier and Khalil 1990, Gautier 1991): the
   identifiable combinations of the parameters to identify. QR with column pivoting of the
   stacked R (columns scaled to unit norm) gives the numerical rank; the base columns are then
   taken in the order of pi (base link first, link parameters before drive parameters), each
   kept if it is independent of those kept before (relative residual > ``tolerance``), so that
   a later link's parameters regroup into an earlier link's as in the closed-form regrouping
   (Khalil and Dombre 2002, sec. 12.5). Every other column is a combination of base columns;
   with beta = pi_B + K pi_D, tau = W_B beta. The condition number is that of W with unit-norm
   columns: its largest over its rank-th singular value.
3. **Weights**: the unconstrained least-squares solution (the one nearest the prior, in the
   scaled coordinates below) gives each joint's noise level s_j (Gautier 1997's weighted least
   squares), and is reported for comparison; nothing keeps it physical.
4. **Physically consistent fit** (:func:`identify`): each link's pseudo-inertia
   J = [[Sigma, h], [h^T, m]] (Sigma = tr(I)/2 E - I, linear in pi_j) is positive
   semi-definite exactly when some mass distribution has these parameters: mass >= 0, the
   inertia about the CoM positive semi-definite and its principal moments satisfying the
   triangle inequality (Wensing, Kim, Slotine 2017). The fit minimizes

       F(pi) = sum_j ||R_j [pi; -1]||^2 / s_j^2  +  w sum_i ((pi_i - prior_i) / sigma_i)^2

   over the identified parameters, subject to J_j >= 0 for every identified link and
   armature, viscous, Coulomb >= 0: a convex problem (a semidefinite program), solved by a
   primal log-barrier method, Newton steps on F - mu (sum_j log det J_j + sum log x) for
   mu from the start's distance to the optimum down to 1e-9 in steps of 10 (Boyd and
   Vandenberghe 2004, ch. 11; :mod:`inverse_dynamics.offline.physical_fit`). Every iterate,
   and so the result, is strictly inside the physical set: each J_j passes a Cholesky test
   with a margin, and a step goes at most 99 % of the way to the boundary. Its tests compare
   quantities far above rounding, so that the result is the same on every BLAS kernel; where
   the method cannot go on, the result is its best physical iterate and
   :attr:`Identification.warnings` says why.
   (Log-Cholesky coordinates of J with scipy's
   ``least_squares``, Rucker and Wensing 2022, were tried first: where a constraint is
   active, as it is whenever the data or the prior push a link against the boundary, the
   optimum lies at infinity in those coordinates, and the solver crept on for thousands of
   evaluations.) The second term pulls the directions that the data does not determine
   towards the prior; in the determined ones it is negligible (w = :data:`PRIOR_WEIGHT` = 1:
   one sigma_i of distance weighs as much as one effort sample off by its noise level). The
   scales are, per link, sigma_m = max(m, m_mean / 10) [kg] for the mass, sigma_m l [kg m]
   for the first moments, sigma_m l^2 [kg m^2] for the inertias (l: the arm's mean link
   length, at least 0.05 m), and per joint max(armature, sigma_m l^2 (sigma_m, prismatic)),
   max(viscous, rms(tau_j) / rms(qd_j)) and max(coulomb, rms(tau_j)).

The excitation that feeds it: :mod:`inverse_dynamics.offline.excitation`.

scipy is imported only when a function needs it (``pip install scipy``).
"""

from dataclasses import dataclass
import math
from typing import Dict, Optional, Sequence, Tuple

from inverse_dynamics.mathematics.dynamics import inverse_dynamics_batch
from inverse_dynamics.mathematics.model import ConfigError, RobotModel
from inverse_dynamics.mathematics.regressor import (
    ACTUATOR_PARAMETERS, link_bodies, LINK_PARAMETERS, model_from_parameter_vector,
    model_to_parameter_vector, parameter_count, parameter_names, torque_regressor_batch)
from inverse_dynamics.offline.physical_fit import _scipy, barrier_fit, pseudo_inertia
import numpy as np

GROUPS = ('inertia', 'friction', 'armature')
PRIOR_WEIGHT = 1.0
RANK_TOLERANCE = 1e-6  # relative residual below which a unit-norm column is dependent
# A parameter has no effect when its column times its scale sigma_i (an effort) is below this
# share of the measured efforts (rounding: the velocity columns of a robot at rest, say).
ZERO_EFFECT = 1e-9
ZERO_COLUMN = 1e-10  # of an excitation: a column below this times the largest one is zero
MIN_SAMPLES = 10
# Coefficients of a regrouping (between unit-norm columns) below this are rounding: the
# dependencies are kinematic, exact, whatever the noise of the efforts.
_COEFFICIENT_ROUNDING = 1e-8
_CHUNK = 4096  # samples per block of the compression


# --- Parameter groups ---------------------------------------------------------------------

def parse_groups(text: str, where: str = '--identify') -> Tuple[str, ...]:
    """
    Return the parameter groups named in a comma-separated list, in :data:`GROUPS` order.

    :param text: e.g. ``'inertia,friction'``.
    :param where: the option's name for the message.
    :return: the groups.
    :raises ConfigError: for an empty list, an unknown or a repeated name.
    """
    names = [name.strip() for name in text.split(',')]
    for name in names:
        if name not in GROUPS:
            raise ConfigError(f'{where}: unknown group {name!r} (the groups are '
                              f'{", ".join(GROUPS)}), got {text!r}')
    if len(set(names)) != len(names):
        raise ConfigError(f'{where}: a group is named twice, got {text!r}')
    return tuple(group for group in GROUPS if group in names)


def free_mask(model: RobotModel, groups: Sequence[str]) -> np.ndarray:
    """
    Return which entries of pi the groups identify (the others stay at the prior's values).

    ``inertia``: the 10 parameters of every link; ``friction``: viscous and Coulomb of every
    joint; ``armature``: every joint's armature.

    :param model: the robot.
    :param groups: names from :data:`GROUPS`.
    :return: a boolean array of length P.
    """
    n = model.dof
    mask = np.zeros(parameter_count(model), dtype=bool)
    drives = mask[LINK_PARAMETERS * n:].reshape(n, ACTUATOR_PARAMETERS)
    if 'inertia' in groups:
        mask[:LINK_PARAMETERS * n] = True
    if 'armature' in groups:
        drives[:, 0] = True
    if 'friction' in groups:
        drives[:, 1:] = True
    return mask


# --- Compression --------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class RegressionData:
    """
    A recording's least-squares system, compressed (see the module docstring, step 1).

    ``factors[j]`` is R_j, (P + 1) x (P + 1) upper triangular, with
    ||W_j pi - tau_j||^2 = ||R_j [pi; -1]||^2; ``samples`` K; ``effort_rms`` and
    ``velocity_rms`` per joint [N m | N], [rad/s | m/s].
    """

    factors: np.ndarray
    samples: int
    effort_rms: np.ndarray
    velocity_rms: np.ndarray

    def squared_errors(self, pi) -> np.ndarray:
        """Return sum_k (Y pi - tau)_j^2 per joint [(N m)^2 | N^2] for the samples."""
        extended = np.append(np.asarray(pi, dtype=float), -1.0)
        return np.square(self.factors @ extended).sum(axis=1)

    def rms_errors(self, pi) -> np.ndarray:
        """Return the RMS of Y pi - tau per joint [N m | N]."""
        return np.sqrt(self.squared_errors(pi) / self.samples)

    def stacked(self, weights=None) -> np.ndarray:
        """Return R of the QR factorization of all joints' rows, weighted by 1/weights_j."""
        scale = np.ones(len(self.factors)) if weights is None else 1.0 / np.asarray(weights)
        rows = (self.factors * scale[:, None, None]).reshape(-1, self.factors.shape[2])
        return _r_factor(rows, self.factors.shape[2])


def _r_factor(rows: np.ndarray, width: int) -> np.ndarray:
    """Return the square upper-triangular R (width x width) of the QR factorization of rows."""
    factor = np.linalg.qr(rows, mode='r')
    if factor.shape[0] < width:
        factor = np.vstack([factor, np.zeros((width - factor.shape[0], width))])
    return factor


def regression_data(model: RobotModel, q, qd, qdd, tau) -> RegressionData:
    """
    Return the compressed least-squares system of samples (see the module docstring).

    :param model: the robot (its kinematics, gravity and smoothing velocities).
    :param q: joint positions, shape (K, N) [rad | m].
    :param qd: joint velocities, shape (K, N) [rad/s | m/s].
    :param qdd: joint accelerations, shape (K, N) [rad/s^2 | m/s^2].
    :param tau: measured efforts, shape (K, N) [N m | N].
    :return: the :class:`RegressionData`.
    """
    q, qd, qdd, tau = (np.ascontiguousarray(value, dtype=np.float64)
                       for value in (q, qd, qdd, tau))
    if not q.shape == qd.shape == qdd.shape == tau.shape or q.ndim != 2 \
            or q.shape[1] != model.dof:
        raise ValueError(f'q, qd, qdd, tau: expected equal shapes (samples, {model.dof}), got '
                         f'{q.shape}, {qd.shape}, {qdd.shape}, {tau.shape}')
    width = parameter_count(model) + 1
    factors = np.zeros((model.dof, 0, width))
    for first in range(0, len(q), _CHUNK):
        part = slice(first, first + _CHUNK)
        regressor = torque_regressor_batch(model, q[part], qd[part], qdd[part])
        rows = np.concatenate([regressor, tau[part, :, None]], axis=2)
        factors = np.array([np.linalg.qr(np.vstack([factors[j], rows[:, j]]), mode='r')
                            for j in range(model.dof)])
    factors = np.array([_r_factor(factor, width) for factor in factors])
    return RegressionData(factors=factors, samples=len(q),
                          effort_rms=np.sqrt(np.mean(np.square(tau), axis=0)),
                          velocity_rms=np.sqrt(np.mean(np.square(qd), axis=0)))


# --- Base parameters ----------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class BaseParameters:
    """
    The identifiable combinations of the free parameters (see the module docstring, step 2).

    ``names``: all P parameter names; ``free``: indices of the parameters to identify;
    ``base``: indices of the base columns, in the order of pi; ``matrix``: rank x P, the base
    parameters beta = matrix @ pi (row i is 1 at base[i] and holds the coefficients of the
    parameters regrouped into it; zero on fixed and unidentifiable parameters);
    ``no_effect``: free parameters whose column is zero (they do not act on these efforts);
    ``condition_number``: of the stacked regressor of the free parameters with unit-norm
    columns, on its ``rank`` non-zero directions.
    """

    names: Tuple[str, ...]
    free: Tuple[int, ...]
    base: Tuple[int, ...]
    matrix: np.ndarray
    no_effect: Tuple[int, ...]
    condition_number: float

    @property
    def rank(self) -> int:
        """Return the number of base parameters."""
        return len(self.base)

    def values(self, pi) -> np.ndarray:
        """Return the base parameters' values beta = matrix @ pi of a parameter vector."""
        return self.matrix @ np.asarray(pi, dtype=float)

    def combinations(self) -> Tuple[Dict[str, float], ...]:
        """Return each base parameter as {name: coefficient}, its own parameter first."""
        result = []
        for row, index in zip(self.matrix, self.base):
            terms = {self.names[index]: 1.0}
            terms.update((self.names[column], float(row[column]))
                         for column in np.flatnonzero(row) if column != index)
            result.append(terms)
        return tuple(result)

    def regrouped(self) -> Tuple[int, ...]:
        """Return the free parameters that act only within combinations of base parameters."""
        inside = set(np.flatnonzero(np.any(self.matrix != 0.0, axis=0)).tolist())
        return tuple(sorted(inside - set(self.base)))

    def identifiability(self, index: int) -> str:
        """
        Return what the data says about parameter ``index``.

        :param index: a position in pi.
        :return: ``'alone'`` (a base parameter by itself), ``'combined'`` (only within a
            combination), ``'no effect'`` (it does not act on these efforts) or ``'fixed'``
            (not identified: the prior's value).
        """
        if index not in self.free:
            return 'fixed'
        involved = np.flatnonzero(self.matrix[:, index])
        if len(involved) == 0:
            return 'no effect'
        if len(involved) == 1 and self.base[involved[0]] == index \
                and np.count_nonzero(self.matrix[involved[0]]) == 1:
            return 'alone'
        return 'combined'


def format_combination(terms: Dict[str, float]) -> str:
    """
    Return a base parameter as text: ``shoulder.izz + shoulder.armature + elbow.m``.

    Coefficients are printed to 6 significant digits, and left out where that gives 1.

    :param terms: {name: coefficient}, the leading parameter first (coefficient 1).
    :return: one line.
    """
    text = ''
    for place, (name, coefficient) in enumerate(terms.items()):
        magnitude = f'{abs(coefficient):.6g}'
        factor = '' if magnitude == '1' else f'{magnitude} '
        if place == 0:
            text = f'{"-" if coefficient < 0 else ""}{factor}{name}'
        else:
            text += f' {"-" if coefficient < 0 else "+"} {factor}{name}'
    return text


def base_parameters(data: RegressionData, model: RobotModel, free,
                    tolerance: float = RANK_TOLERANCE) -> BaseParameters:
    """
    Return the base parameters of the free columns of a compressed regressor.

    :param data: the compressed system (:func:`regression_data`).
    :param model: the robot (for the parameter names).
    :param free: boolean mask (length P) of the parameters to identify (:func:`free_mask`).
    :param tolerance: relative residual of a unit-norm column below which it depends on the
        columns kept before it. A column whose effect (its norm times the parameter's scale,
        :func:`prior_scales`) is below :data:`ZERO_EFFECT` of the measured efforts' has none.
    :return: the :class:`BaseParameters`; rank 0 if no free column acts.
    """
    scipy = _scipy()
    count = parameter_count(model)
    names = parameter_names(model)
    free = np.flatnonzero(np.asarray(free, dtype=bool))
    stacked = data.stacked()[:, :count]
    columns = stacked[:, free]
    norms = np.linalg.norm(columns, axis=0)
    efforts = math.sqrt(data.samples * float(np.square(data.effort_rms).sum()))
    acting = norms * prior_scales(model, data)[free] > ZERO_EFFECT * max(efforts, 1e-300)
    no_effect = tuple(int(index) for index in free[~acting])
    indices = free[acting]
    unit = columns[:, acting] / norms[acting]
    matrix = np.zeros((0, count))
    base = []
    condition = math.inf
    if len(indices):
        # the numerical rank, by pivoted QR
        _, diagonal, _ = scipy.linalg.qr(unit, mode='economic', pivoting=True)
        pivots = np.abs(np.diag(diagonal))
        rank = int(np.count_nonzero(pivots > tolerance * pivots[0]))
        # the base columns in the order of pi (greedy Gram-Schmidt, twice for stability)
        basis = np.zeros((unit.shape[0], 0))
        kept = []
        for place in range(unit.shape[1]):
            vector = unit[:, place]
            for _ in range(2):
                vector = vector - basis @ (basis.T @ vector)
            residual = float(np.linalg.norm(vector))
            if residual > tolerance and len(kept) < rank:
                basis = np.column_stack([basis, vector / residual])
                kept.append(place)
        dependent = [place for place in range(unit.shape[1]) if place not in kept]
        coefficients = np.linalg.lstsq(unit[:, kept], unit[:, dependent], rcond=None)[0]
        matrix = np.zeros((len(kept), count))
        for row, place in enumerate(kept):
            matrix[row, indices[place]] = 1.0
            for column, other in enumerate(dependent):
                value = coefficients[row, column] * norms[acting][other] / norms[acting][place]
                if abs(coefficients[row, column]) > _COEFFICIENT_ROUNDING:
                    matrix[row, indices[other]] = value
        base = [int(indices[place]) for place in kept]
        singular = np.linalg.svd(unit, compute_uv=False)
        condition = float(singular[0] / singular[len(kept) - 1])
    return BaseParameters(names=names, free=tuple(int(index) for index in free),
                          base=tuple(base), matrix=matrix, no_effect=no_effect,
                          condition_number=condition)


# --- Physical consistency ------------------------------------------------------------------

def physical_link(mass: float, com, inertia, mass_floor: float,
                  length: float) -> Tuple[np.ndarray, bool]:
    """
    Return a link's 10 parameters, moved strictly inside the physical set if need be.

    A link that is no physical body with some thickness (Sigma_c = tr(I_c)/2 E - I_c, the
    second moment about the CoM, not positive definite: an inertia that violates the triangle
    inequality, as the seed robot's Izz-only links do, or a point mass), or a lighter one than
    ``mass_floor``, gets the eigenvalues of Sigma_c raised to max(1e-3 of its largest,
    1e-6 m length^2) and the mass raised to ``mass_floor``.

    :param mass: [kg].
    :param com: centre of mass [m].
    :param inertia: inertia about the CoM [kg m^2].
    :param mass_floor: the smallest mass [kg] to return, > 0.
    :param length: the arm's length scale [m].
    :return: (the link's 10 parameters, whether it had to be moved).
    """
    com = np.asarray(com, dtype=float) if mass > 0.0 else np.zeros(3)
    moved = mass < mass_floor
    mass = max(mass, mass_floor)
    inertia = np.asarray(inertia, dtype=float)
    central = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    values, vectors = np.linalg.eigh(0.5 * (central + central.T))
    floor = max(1e-3 * float(values.max()), 1e-6 * mass * length ** 2)
    if values.min() < floor:
        moved = True
        central = vectors @ np.diag(np.maximum(values, floor)) @ vectors.T
        inertia = np.trace(central) * np.eye(3) - central
    origin = inertia + mass * (com @ com * np.eye(3) - np.outer(com, com))
    return np.array([mass, *(mass * com), origin[0, 0], origin[0, 1], origin[1, 1],
                     origin[0, 2], origin[1, 2], origin[2, 2]]), moved


def is_physical(pi, model: RobotModel) -> Optional[str]:
    """
    Return None if ``pi`` is physically consistent, else what is not.

    Consistent: every link's pseudo-inertia positive semi-definite (mass >= 0, inertia about
    the CoM positive semi-definite with the triangle inequality; Wensing et al. 2017) and every
    armature and friction value >= 0.

    :param pi: a parameter vector (length P).
    :param model: the robot (for the names).
    :return: None, or a short reason naming the first offending parameter.
    """
    pi = np.asarray(pi, dtype=float)
    n = model.dof
    for j, name in enumerate(model.joint_names):
        link = pi[LINK_PARAMETERS * j:LINK_PARAMETERS * (j + 1)]
        pseudo = pseudo_inertia(link)
        if link[0] < 0.0:
            return f'{name}.m = {link[0]:.6g} kg < 0'
        smallest = float(np.linalg.eigvalsh(pseudo).min())
        if smallest < -1e-12 * max(1.0, float(np.abs(pseudo).max())):
            return (f'{name}: pseudo-inertia not positive semi-definite (smallest eigenvalue '
                    f'{smallest:.3g} kg m^2: no body has these mass, CoM and inertia)')
    drives = pi[LINK_PARAMETERS * n:].reshape(n, ACTUATOR_PARAMETERS)
    for (j, column), value in np.ndenumerate(drives):
        if value < 0.0:
            key = ('armature', 'viscous', 'coulomb')[column]
            return f'{model.joint_names[j]}.{key} = {value:.6g} < 0'
    return None


# --- The fit ------------------------------------------------------------------------------

def prior_scales(model: RobotModel, data: RegressionData) -> np.ndarray:
    """
    Return the scale sigma_i of each parameter's distance to the prior (module docstring).

    :param model: the prior.
    :param data: the fitting data (for the friction scales).
    :return: positive scales, length P, in the parameters' units.
    """
    bodies = link_bodies(model)
    masses = np.array([mass for mass, _, _ in bodies])
    mean_mass = float(masses.mean()) if masses.any() else 1.0
    length = max(0.05, float(np.mean([max(np.linalg.norm(joint.origin_xyz),
                                          np.linalg.norm(com))
                                      for joint, (_, com, _) in zip(model.joints, bodies)])))
    scales = np.empty(parameter_count(model))
    n = model.dof
    drives = scales[LINK_PARAMETERS * n:].reshape(n, ACTUATOR_PARAMETERS)
    for j, joint in enumerate(model.joints):
        mass = max(masses[j], 0.1 * mean_mass)
        scales[LINK_PARAMETERS * j:LINK_PARAMETERS * (j + 1)] = (
            [mass] + [mass * length] * 3 + [mass * length ** 2] * 6)
        effort = max(float(data.effort_rms[j]), 1e-6)
        drives[j] = (max(joint.armature, mass if joint.is_prismatic else mass * length ** 2),
                     max(joint.viscous_friction, effort / max(float(data.velocity_rms[j]),
                                                              1e-3)),
                     max(joint.coulomb_friction, effort))
    return scales


def noise_levels(data: RegressionData, pi, rank: int) -> np.ndarray:
    """
    Return each joint's effort noise s_j [N m | N], from the residuals of a least-squares fit.

    s_j^2 = ||W_j pi - tau_j||^2 / (K - rank / N) (Gautier 1997), at least 1e-8 of the joint's
    RMS effort (noise-free data would otherwise weigh infinitely).

    :param data: the compressed system.
    :param pi: the least-squares solution.
    :param rank: the number of base parameters it fitted.
    :return: s, length N.
    """
    dof = len(data.factors)
    freedom = max(data.samples - rank / dof, 1.0)
    noise = np.sqrt(data.squared_errors(pi) / freedom)
    return np.maximum(noise, np.maximum(1e-8 * data.effort_rms, 1e-12))


def least_squares_solution(data: RegressionData, base: BaseParameters, prior_pi, scales,
                           weights=None) -> np.ndarray:
    """
    Return the unconstrained (weighted) least-squares parameters nearest the prior.

    Among all pi that fit the data best, with the fixed parameters at the prior's values, the
    one with the smallest sum_i ((pi_i - prior_i) / scales_i)^2. It fits the base parameters
    and nothing keeps it physical.

    :param data: the compressed system.
    :param base: its base parameters (the free parameters and the rank).
    :param prior_pi: the prior's parameter vector.
    :param scales: the parameters' scales (:func:`prior_scales`).
    :param weights: per joint noise levels s_j (None: all 1).
    :return: pi, length P.
    """
    prior_pi = np.asarray(prior_pi, dtype=float)
    stacked = data.stacked(weights)
    free = np.array(base.free, dtype=int)
    pi = prior_pi.copy()
    if base.rank == 0:
        return pi
    matrix = stacked[:, :-1][:, free] * scales[free]
    target = -stacked @ np.append(prior_pi, -1.0)
    left, singular, right = np.linalg.svd(matrix, full_matrices=False)
    rank = base.rank
    step = right[:rank].T @ ((left[:, :rank].T @ target) / singular[:rank])
    pi[free] += scales[free] * step
    return pi


def _origin_inertia(link) -> np.ndarray:
    """Return the 3x3 inertia about the origin [kg m^2] of a link's 10 parameters."""
    return np.array([[link[4], link[5], link[7]], [link[5], link[6], link[8]],
                     [link[7], link[8], link[9]]])


def _regularized_solution(stacked, prior_pi, free, scales, prior_weight) -> np.ndarray:
    """Return the minimizer of the fit's objective without the physical constraints."""
    matrix = stacked[:, :-1][:, free] * scales[free]
    target = -stacked @ np.append(prior_pi, -1.0)
    size = len(free)
    step = np.linalg.lstsq(np.vstack([matrix, math.sqrt(prior_weight) * np.eye(size)]),
                           np.concatenate([target, np.zeros(size)]), rcond=None)[0]
    pi = np.array(prior_pi, dtype=float)
    pi[free] += scales[free] * step
    return pi


@dataclass(frozen=True, eq=False)
class Identification:
    """
    The result of :func:`identify`.

    ``model``: the identified robot (physically consistent, no payload: a payload of the
    prior is in its link); ``parameters``: its pi; ``prior_parameters``: the prior's pi
    (payload merged); ``least_squares``: the unconstrained solution nearest the prior, and
    ``least_squares_problem``: None if it is physically consistent, else why not;
    ``base``: the base parameters of the fitting data; ``noise``: per joint s_j [N m | N];
    ``scales``: the sigma_i of the prior term; ``groups``; ``free``: the mask of identified
    parameters; ``solver``: a one-line summary of the nonlinear solve; ``notes``: remarks on
    the fit; ``warnings``: why the fit stopped before it converged, if it did (its result is
    then its best physical iterate, not the optimum).
    """

    model: RobotModel
    parameters: np.ndarray
    prior: RobotModel
    prior_parameters: np.ndarray
    least_squares: np.ndarray
    least_squares_problem: Optional[str]
    base: BaseParameters
    noise: np.ndarray
    scales: np.ndarray
    groups: Tuple[str, ...]
    free: np.ndarray
    solver: str
    notes: Tuple[str, ...] = ()
    warnings: Tuple[str, ...] = ()


def identify(prior: RobotModel, data: RegressionData, groups: Sequence[str] = GROUPS,
             prior_weight: float = PRIOR_WEIGHT) -> Identification:
    """
    Identify a robot's physically consistent parameters from compressed samples.

    :param prior: the robot: its kinematics, gravity, effort limits and smoothing velocities
        are kept, its inertial and drive values are the start and the prior.
    :param data: the fitting samples (:func:`regression_data` of ``prior``).
    :param groups: the parameter groups to identify (:data:`GROUPS`).
    :param prior_weight: w > 0 of the prior term (module docstring).
    :return: the :class:`Identification`.
    :raises ConfigError: if the samples excite none of the parameters to identify (rank 0).
    :raises ValueError: if ``prior_weight`` is not finite and > 0.
    """
    if not (math.isfinite(prior_weight) and prior_weight > 0.0):
        raise ValueError(f'prior_weight: must be finite and > 0, got {prior_weight!r}')
    groups = tuple(groups)
    free = free_mask(prior, groups)
    base = base_parameters(data, prior, free)
    if base.rank == 0:
        raise ConfigError(
            'the motion excites none of the parameters to identify (every regressor column of '
            f'{", ".join(groups)} is zero: did the robot move?)')
    prior_pi = model_to_parameter_vector(prior)
    scales = prior_scales(prior, data)
    unweighted = least_squares_solution(data, base, prior_pi, scales)
    noise = noise_levels(data, unweighted, base.rank)
    least_squares = least_squares_solution(data, base, prior_pi, scales, noise)
    stacked = data.stacked(noise)
    n = prior.dof
    links = list(range(n)) if 'inertia' in groups else []
    free_indices = np.flatnonzero(free)
    drive_indices = free_indices[free_indices >= LINK_PARAMETERS * n]
    length = scales[1] / scales[0]  # sigma_h / sigma_m: the length scale l
    # The start: the regularized unconstrained solution (the optimum, where it is physical),
    # moved strictly inside the physical set link by link.
    start = _regularized_solution(stacked, prior_pi, free_indices, scales, prior_weight)
    bodies = link_bodies(prior)
    for j in links:
        span = slice(LINK_PARAMETERS * j, LINK_PARAMETERS * (j + 1))
        floor = 1e-3 * scales[LINK_PARAMETERS * j]
        link = start[span]
        body = bodies[j]
        if link[0] > floor:
            com = link[1:4] / link[0]
            body = (link[0], com, _origin_inertia(link) - link[0] * (
                com @ com * np.eye(3) - np.outer(com, com)))
        start[span] = physical_link(*body, floor, length)[0]
    start[drive_indices] = np.maximum(start[drive_indices], 1e-6 * scales[drive_indices])
    fit = barrier_fit(stacked, prior_pi, free_indices, scales, links, start, prior_weight)
    model = model_from_parameter_vector(prior, fit.parameters)
    problem = is_physical(prior_pi, prior)
    notes = () if problem is None else (
        f'the prior is no physical body ({problem}); the fit stays inside the physical set',)
    return Identification(
        model=model, parameters=fit.parameters, prior=prior, prior_parameters=prior_pi,
        least_squares=least_squares, least_squares_problem=is_physical(least_squares, prior),
        base=base, noise=noise, scales=scales, groups=groups, free=free,
        solver=f'log-barrier Newton method, {fit.steps} steps, last barrier weight '
               f'{fit.barrier:.2g}', notes=notes,
        warnings=() if fit.warning is None else (fit.warning,))


def rms_errors(model: RobotModel, q, qd, qdd, tau) -> np.ndarray:
    """
    Return the RMS of the model's efforts minus measured efforts, per joint [N m | N].

    :param model: the robot.
    :param q: joint positions, shape (K, N) [rad | m].
    :param qd: joint velocities, shape (K, N) [rad/s | m/s].
    :param qdd: joint accelerations, shape (K, N) [rad/s^2 | m/s^2].
    :param tau: measured efforts, shape (K, N) [N m | N].
    :return: shape (N,).
    """
    predicted = inverse_dynamics_batch(model, q, qd, qdd)
    return np.sqrt(np.mean(np.square(predicted - np.asarray(tau, dtype=float)), axis=0))
