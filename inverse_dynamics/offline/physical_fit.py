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
The physically consistent fit's solver: pseudo-inertias, and a log-barrier method inside them.

Legend (SI units): a link's 10 parameters [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]
[kg, kg m, kg m^2] about the joint-frame origin; its pseudo-inertia J = [[Sigma, h], [h^T, m]]
(Sigma = tr(I)/2 E - I, h = m c), positive semi-definite exactly when some mass distribution
has these parameters (Wensing, Kim, Slotine 2017); y the fit's scaled unknowns
(:mod:`inverse_dynamics.offline.identification`, step 4).

:func:`barrier_fit` minimizes |A y - b|^2 + w |y|^2 over strictly physical links and positive
drive values by a primal log-barrier method (Boyd and Vandenberghe 2004, ch. 11) built to give
the same answer on every BLAS kernel: a Cholesky test with a margin
(:func:`pseudo_inertia_factor`), fraction-to-the-boundary steps, Newton steps from a
least-squares system (no inverse of J), and stopping tests far above rounding.
"""

import math
from typing import NamedTuple, Optional

from inverse_dynamics.mathematics.model import ConfigError
from inverse_dynamics.mathematics.regressor import ACTUATOR_PARAMETERS, LINK_PARAMETERS
import numpy as np

SCIPY_HINT = ('the identification needs scipy: pip install scipy (or run make in the '
              'inverse_dynamics repository)')
BARRIER_FINAL = 1e-9  # the last weight of the log barrier of the physical set
BARRIER_REDUCTION = 0.1  # the barrier weight's factor from one centre to the next
BOUNDARY_FRACTION = 0.99  # of the largest step that stays physical (fraction to the boundary)
ARMIJO = 0.25  # a step's decrease, at least this share of the linear model's
HALVINGS = 60  # of a step, at most, before the fit stops
NEWTON_STEPS = 100  # per barrier weight, at most
CENTRED = 1e-6  # squared Newton decrement / barrier weight below which a point is a centre
ROUNDING_MARGIN = 1e3  # the stopping test's distance above what rounding can resolve
# Smallest eigenvalue of an iterate's Jacobi-scaled pseudo-inertia (4500 times the rounding
# unit), and of a centre's before the barrier weight stops decreasing.
FEASIBILITY_MARGIN = 1e-12
SLACK_FLOOR = 1e-9


def _scipy():
    try:
        import scipy.linalg
        import scipy.optimize
    except ImportError as error:
        raise ConfigError(SCIPY_HINT) from error
    return scipy


def _pseudo_basis() -> np.ndarray:
    """Return E_a = dJ / dpi_a (10 x 4 x 4): J = [[Sigma, h], [h^T, m]], Sigma = tr(I)/2 E - I."""
    basis = np.zeros((LINK_PARAMETERS, 4, 4))
    basis[0, 3, 3] = 1.0
    for axis in range(3):
        basis[1 + axis, axis, 3] = basis[1 + axis, 3, axis] = 1.0
    for place, (row, col) in enumerate(((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))):
        if row == col:
            basis[4 + place, :3, :3] = 0.5 * np.eye(3)
            basis[4 + place, row, row] -= 1.0
        else:
            basis[4 + place, row, col] = basis[4 + place, col, row] = -1.0
    return basis


_PSEUDO_BASIS = _pseudo_basis()


def pseudo_inertia(link) -> np.ndarray:
    """
    Return a link's pseudo-inertia J = [[Sigma, h], [h^T, m]] of its 10 parameters.

    Sigma = tr(I)/2 E - I is the second moment of the mass about the joint-frame origin
    [kg m^2]; J is positive semi-definite exactly when some mass distribution has these
    parameters (Wensing, Kim, Slotine 2017).

    :param link: [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] [kg, kg m, kg m^2].
    :return: J, 4 x 4.
    """
    return np.tensordot(np.asarray(link, dtype=float), _PSEUDO_BASIS, axes=1)


class BarrierFit(NamedTuple):
    """The outcome of :func:`barrier_fit`: pi, Newton steps, last barrier weight, warning."""

    parameters: np.ndarray
    steps: int
    barrier: float
    warning: Optional[str]


def pseudo_inertia_factor(link) -> Optional[np.ndarray]:
    """
    Return the Cholesky factor L (J = L L^T) of a strictly physical link's pseudo-inertia.

    Strictly physical: J finite with a positive diagonal, and J~ - FEASIBILITY_MARGIN E positive
    definite (np.linalg.cholesky succeeds), J~ = D J D its Jacobi scaling (unit diagonal,
    D = diag(J)^(-1/2)). The margin keeps every iterate far enough inside that its factor
    solves to many digits on any BLAS kernel; a pseudo-inertia singular to rounding (Cholesky
    succeeding on a smallest eigenvalue of 1e-16) is refused.

    :param link: the link's 10 parameters [kg, kg m, kg m^2].
    :return: L, 4 x 4 lower triangular, or None if the link is not strictly physical.
    """
    pseudo = pseudo_inertia(link)
    diagonal = np.diag(pseudo)
    if not (np.all(np.isfinite(pseudo)) and np.all(diagonal > 0.0)):
        return None
    scale = 1.0 / np.sqrt(diagonal)
    scaled = pseudo * np.outer(scale, scale)
    try:
        np.linalg.cholesky(scaled - FEASIBILITY_MARGIN * np.eye(4))
        lower = np.linalg.cholesky(scaled)
    except np.linalg.LinAlgError:
        return None
    return lower / scale[:, None]


def relative_slack(link) -> float:
    """Return the smallest eigenvalue of a link's Jacobi-scaled pseudo-inertia (1 at most)."""
    pseudo = pseudo_inertia(link)
    if not (np.all(np.isfinite(pseudo)) and np.all(np.diag(pseudo) > 0.0)):
        return 0.0
    scale = 1.0 / np.sqrt(np.diag(pseudo))
    return float(np.linalg.eigvalsh(pseudo * np.outer(scale, scale))[0])


_UPPER = np.triu_indices(4)
# vec(M) . vec(N) = tr(M N) for symmetric M, N over the upper triangle with these weights
_UPPER_WEIGHTS = np.where(_UPPER[0] == _UPPER[1], 1.0, math.sqrt(2.0))
_UPPER_IDENTITY = (_UPPER[0] == _UPPER[1]).astype(float)


def barrier_fit(stacked, prior_pi, free, scales, links, start, prior_weight) -> BarrierFit:
    """
    Return the parameters minimizing the fit's objective over the physical set.

    In y = (pi_F - prior_F) / sigma_F the objective is f(y) = |A y - b|^2 + w |y|^2 =
    |R y - c|^2 + const (R, c from the QR factorization of [A; sqrt(w) E]), and the method is
    a primal log-barrier (path-following) method (Boyd and Vandenberghe 2004, ch. 11): for
    mu = mu_0, mu_0 / 10, ..., BARRIER_FINAL, damped Newton steps on
    f(y) - mu (sum_j log det J_j + sum_d log x_d), J_j the identified links' pseudo-inertias,
    x_d the identified drive values, from the last centre. mu_0 = (f(start) - min f) / nu
    (nu = 4 per link + 1 per drive) makes the bound nu mu on the distance to the optimum
    that of the start.

    - Every iterate is strictly physical (:func:`pseudo_inertia_factor`, x_d > 0): a step goes at
      most BOUNDARY_FRACTION of the way to the boundary along its direction (fraction to the
      boundary: the largest step is 1 / max(-eig(L^-1 D_j L^-T), -dx_d / x_d)), and is halved
      until it decreases the objective (Armijo) and its point passes the Cholesky test.
    - The Newton step solves the least-squares form of the Newton system,
      [R; sqrt(mu / 2) V] d ~ [c - R y; sqrt(mu / 2) v], V the rows vec(L^-1 E_a L^-T)
      (triangular solves with L, no inverse of J) and diag(sigma_d / x_d): its condition
      number is the square root of the Newton matrix's. The objective along the step is
      evaluated as t s + t^2 q - mu sum log(1 + t lambda_i) (lambda_i the eigenvalues above),
      a difference free of the cancellation of large sums.
    - A centre is reached when the squared Newton decrement d^T H d is below CENTRED mu (or
      far below what rounding of the gradient allows); mu stops decreasing at BARRIER_FINAL,
      or earlier once a centre has a link within SLACK_FLOOR of the boundary (its Jacobi-scaled
      pseudo-inertia's smallest eigenvalue): closer, the barrier's derivatives are rounding.
    - At most NEWTON_STEPS steps per barrier weight. Where the method cannot go on (no
      descent, no physical step, the step budget spent, non-finite data) it returns its best
      physical iterate (the last centre, or a later iterate with a smaller f) and a one-line
      warning saying why.

    :param stacked: R of the stacked weighted least-squares system [W, tau] (P + 1 columns).
    :param prior_pi: the prior's parameters pi (length P).
    :param free: the indices of the identified parameters, increasing.
    :param scales: sigma_i of every parameter (length P).
    :param links: the identified links (all of a link's 10 parameters are in ``free``).
    :param start: a strictly physical pi to start from.
    :param prior_weight: w > 0.
    :return: the :class:`BarrierFit`.
    """
    scipy = _scipy()
    matrix = stacked[:, :-1][:, free] * scales[free]
    target = -stacked @ np.append(prior_pi, -1.0)
    size = len(free)
    sigma = scales[free]
    link_columns = [np.searchsorted(free, np.arange(LINK_PARAMETERS * j,
                                                    LINK_PARAMETERS * (j + 1)))
                    for j in links]
    drives = np.flatnonzero(free >= LINK_PARAMETERS * (len(prior_pi) // (
        LINK_PARAMETERS + ACTUATOR_PARAMETERS)))
    nu = 4 * len(link_columns) + len(drives)

    def parameters(y):
        pi = np.array(prior_pi, dtype=float)
        pi[free] += sigma * y
        return pi

    def factors(y):
        """Return the links' Cholesky factors at y, or None if y is not strictly physical."""
        pi = parameters(y)
        values = pi[free[drives]]
        if not (np.all(np.isfinite(y)) and np.all(values > 0.0)):
            return None
        found = []
        for columns in link_columns:
            lower = pseudo_inertia_factor(pi[free[columns]])
            if lower is None:
                return None
            found.append(lower)
        return found

    y = (start[free] - prior_pi[free]) / sigma
    current = factors(y)
    if not (np.all(np.isfinite(matrix)) and np.all(np.isfinite(target))):
        return BarrierFit(parameters(y), 0, math.nan,
                          'the fit did not run: the regression data are not finite; the '
                          'result is its start')
    if current is None:
        return BarrierFit(parameters(y), 0, math.nan,
                          'the fit did not run: its start is not strictly physical; the '
                          'result is that start')
    orthogonal, upper = np.linalg.qr(np.vstack([matrix, math.sqrt(prior_weight) * np.eye(size)]))
    centre = orthogonal.T @ np.concatenate([target, np.zeros(size)])
    upper_norm = float(np.linalg.norm(upper))
    identity = np.eye(4)
    basis = [_PSEUDO_BASIS * sigma[columns][:, None, None] for columns in link_columns]

    def excess(y):
        """Return f(y) - min f over all y (>= 0)."""
        residual = upper @ y - centre
        return float(residual @ residual)

    def newton(y, lowers, mu):
        """Return (d, R d, the lambda_i of d, d^T H d, the centring tolerance) at y."""
        root = math.sqrt(0.5 * mu)
        rows, right = [upper], [centre - upper @ y]
        products, barrier_norm = [], 0.0
        for columns, lower, link_basis in zip(link_columns, lowers, basis):
            inverse = scipy.linalg.solve_triangular(lower, identity, lower=True)
            product = np.einsum('ik,akl,jl->aij', inverse, link_basis, inverse)  # L^-1 E_a L^-T
            products.append(product)
            block = np.zeros((len(_UPPER_WEIGHTS), size))
            block[:, columns] = (product[:, _UPPER[0], _UPPER[1]] * _UPPER_WEIGHTS).T
            rows.append(root * block)
            right.append(root * _UPPER_IDENTITY)
            barrier_norm += float(np.linalg.norm(block))
        values = parameters(y)[free[drives]]
        ratios = sigma[drives] / values
        block = np.zeros((len(drives), size))
        block[np.arange(len(drives)), drives] = ratios
        rows.append(root * block)
        right.append(np.full(len(drives), root))
        system = np.vstack(rows)
        norms = np.linalg.norm(system, axis=0)
        # column-scaled QR: a drive's barrier row, however large, scales only its own column
        orthogonal, triangle = np.linalg.qr(system / norms)
        step = scipy.linalg.solve_triangular(
            triangle, orthogonal.T @ np.concatenate(right)) / norms
        eigenvalues = [np.linalg.eigvalsh(np.tensordot(step[columns], product, axes=1))
                       for columns, product in zip(link_columns, products)]
        eigenvalues = np.concatenate(eigenvalues + [ratios * step[drives]])
        moved = upper @ step
        decrement = 2.0 * float(moved @ moved) + mu * float(eigenvalues @ eigenvalues)
        # what rounding of the gradient (2 R^T (R y - c) - mu grad log det) can leave of the
        # decrement, times ROUNDING_MARGIN^2: the stopping test never reads the last bits
        gradient_scale = (2.0 * upper_norm * math.sqrt(excess(y))
                          + mu * (barrier_norm + float(np.linalg.norm(ratios))))
        rounding = (ROUNDING_MARGIN * np.finfo(float).eps * gradient_scale) ** 2 / (
            2.0 * prior_weight)
        return step, moved, eigenvalues, decrement, max(CENTRED * mu, rounding)

    best_y, best_excess = y, excess(y)
    mu = max(best_excess / max(nu, 1), BARRIER_FINAL)
    steps = 0
    warning = None
    while warning is None:
        for _ in range(NEWTON_STEPS):
            step, moved, eigenvalues, decrement, tolerance = newton(y, current, mu)
            if not (math.isfinite(decrement) and np.all(np.isfinite(step))):
                warning = 'a Newton step was not finite'
                break
            if decrement <= tolerance:
                break
            residual = upper @ y - centre
            slope = 2.0 * float(residual @ moved)
            curvature = float(moved @ moved)
            descent = slope - mu * float(eigenvalues.sum())  # d/dt at t = 0
            if descent >= 0.0:
                warning = (f'the Newton step is no descent (decrement^2 {decrement:.3g} at '
                           f'barrier weight {mu:.3g})')
                break
            shrinking = eigenvalues < 0.0
            largest = 1.0 / float(-eigenvalues[shrinking].min()) if shrinking.any() \
                else math.inf
            length = min(1.0, BOUNDARY_FRACTION * largest)
            accepted = None
            for _ in range(HALVINGS):
                change = (length * slope + length * length * curvature
                          - mu * float(np.log1p(length * eigenvalues).sum()))
                if change <= ARMIJO * length * descent:
                    accepted = factors(y + length * step)
                    if accepted is not None:
                        break
                length *= 0.5
            steps += 1
            if accepted is None:
                warning = (f'no step along the Newton direction decreases the objective inside '
                           f'the physical set (decrement^2 {decrement:.3g} at barrier weight '
                           f'{mu:.3g})')
                break
            y, current = y + length * step, accepted
            if excess(y) < best_excess:
                best_y, best_excess = y, excess(y)
        else:
            warning = (f'{NEWTON_STEPS} Newton steps did not centre barrier weight {mu:.3g}')
        if warning is not None:
            break
        best_y, best_excess = y, excess(y)  # a centre: the best point of the path so far
        if mu <= BARRIER_FINAL:
            break
        pi = parameters(y)
        if min((relative_slack(pi[free[columns]]) for columns in link_columns),
               default=1.0) < SLACK_FLOOR:
            break
        mu = max(BARRIER_REDUCTION * mu, BARRIER_FINAL)
    if warning is not None:
        warning = (f'the physically consistent fit stopped early: {warning}; the result is its '
                   f'best physical iterate (after {steps} Newton steps)')
    return BarrierFit(parameters(best_y), steps, mu, warning)
