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
Closed-form (symbolic) M(q), C(q, qd), g(q) and link Jacobians of a serial chain, with sympy.

Only this module needs sympy, and it imports sympy when a function runs (:func:`require_sympy`
says what to install), so importing it never fails and the rest of the package never needs it.

Legend (SI units, REP 103; i, j, k = 1..N): q1..qN joint positions [rad | m], qd1..qdN joint
velocities [rad/s | m/s]; p_i link i's centre of mass [m], R_i its orientation, Jv_i and Jw_i
(3 x N) its linear and angular Jacobians, all in base-frame axes; m_i [kg], I_i (about the
centre of mass, in joint i's frame) [kg m^2]; g0 the gravity vector [m/s^2].

Method (Spong, Hutchinson, Vidyasagar 2006, sec. 7.4-7.5; the seed document follows it):

- p_i and R_i by forward kinematics (as in :mod:`inverse_dynamics.mathematics.kinematics`), Jv_i =
dp_i/dq,
  column j of Jw_i the axis z_j of a revolute joint j <= i, else zero;
- M = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i, evaluated with both Jacobians in link
  i's own frame (R_i^T Jv_i, R_i^T Jw_i): the sum is the same, and there column j depends on
  q_{j+1}..q_i only, which keeps a six-joint derivation to seconds;
- C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k (Christoffel symbols);
- g = dV/dq with the potential energy V = -sum_i m_i g0^T p_i, i.e. g = -sum_i m_i Jv_i^T g0.

The algebra runs in a sparse polynomial ring over the rationals whose generators are sin(q_j)
and cos(q_j) of the revolute joints, q_j of the prismatic ones, qd and the parameter symbols.
After every product an entry is reduced modulo sin(q_j)^2 + cos(q_j)^2 - 1 (a Groebner basis,
so this remainder is a normal form and terms that vanish identically cancel exactly);
d/dq_j of a revolute joint is cos(q_j) d/dsin(q_j) - sin(q_j) d/dcos(q_j). Each result is then
written as a sum of sines and cosines of integer combinations of the joint angles (cos(q1 + q2)
rather than products; cos(q)^2 becomes (1 + cos(2 q))/2), each multiplied by its coefficient,
factored when that is cheap (at most ``FACTOR_MAX_TERMS`` terms and ``FACTOR_MAX_DIGITS``
digits). Nothing here can run into the open-ended search of ``sympy.simplify``, and for the
seed robot the result is the document's form (C12 = -a1 sin(q2) (qd1 + qd2) K').

Numbers are exact: the decimal a float prints as (0.1 is 1/10); rotation and axis entries
within ``SNAP_TOLERANCE`` (1e-9) of an integer are that integer (cos(pi/2) is 0, also for a
URDF's rpy 1.57079632679). A tilted axis or an rpy angle other than a multiple of pi/2 gives
entries that are orthonormal only to 1e-16, so for such a model terms below ``CHOP`` times the
largest coefficient of their entry are dropped as noise.

With ``symbolic_parameters``, every non-zero mass, origin and centre-of-mass component and
inertia entry becomes a real symbol named after its key, joints numbered from 1 (joint names
are free-form strings); a symbol stands for the signed value (``cz4`` = -0.1 for
``joint4.com: [0, 0, -0.1]``); zeros stay 0 so that expressions stay small; axes, origin rpy
and gravity stay numeric:

=================================  ====================  ========
key                                symbols               unit
=================================  ====================  ========
``<joint i>.mass``                 ``mi``                kg
``<joint i>.origin_xyz`` x, y, z   ``oxi``, ``oyi``,     m
                                   ``ozi``
``<joint i>.com`` x, y, z          ``cxi``, ``cyi``,     m
                                   ``czi``
``<joint i>.inertia.ixx`` ...      ``Ixxi`` ... ``Izzi``  kg m^2
=================================  ====================  ========
"""

from dataclasses import dataclass
from decimal import Decimal
import math
import time
from types import MappingProxyType
from typing import Callable, List, Mapping, Optional, Tuple

from inverse_dynamics.mathematics.model import ConfigError, RobotModel, rpy_to_matrix

# Above this many joints the derivation warns that it may take long: the terms of a generic
# chain multiply by about six per joint.
LARGE_MODEL_DOF = 7
# Rotation and axis entries this close to an integer are that integer: cos(pi/2) rounds to
# 6e-17, and URDF files write pi/2 as 1.57079632679 (cos = 5e-12). Exact entries keep the
# expressions short; the model changes by at most this much.
SNAP_TOLERANCE = 1e-9
# Relative size of the terms dropped as rounding noise in models with non-integer rotations.
CHOP = 1e-14
# A coefficient is factored for display if it has at most this many terms and digits (in any
# numerator or denominator); factoring longer ones can take minutes and gains nothing.
FACTOR_MAX_TERMS = 60
FACTOR_MAX_DIGITS = 24
# Text and LaTeX show rationals as decimals: exactly up to this many significant digits, longer
# ones rounded to it (JSON keeps them exact).
DISPLAY_DIGITS = 17

_INERTIA_ENTRIES = (('ixx', 0, 0), ('ixy', 0, 1), ('ixz', 0, 2),
                    ('iyy', 1, 1), ('iyz', 1, 2), ('izz', 2, 2))
# Scalar link parameters: (Joint attribute and key suffix, symbol prefix, unit, whether it is
# a joint-space inertia added to M's diagonal).
_SCALAR_PARAMETERS = (
    ('mass', 'm', 'kg', False),
    ('armature', 'Ia', 'kg m^2 | kg', True),  # on M's diagonal: the drive's reflected inertia
)
_VECTOR_PARAMETERS = (('origin_xyz', 'o', 'm'), ('com', 'c', 'm'))
_UNITS = {'inertia': 'kg m^2'}
_UNITS.update({key: unit for key, _, unit, _ in _SCALAR_PARAMETERS})
_UNITS.update({key: unit for key, _, unit in _VECTOR_PARAMETERS})

Progress = Optional[Callable[[str], None]]


def require_sympy():
    """
    Return the sympy module, or raise a ConfigError that says how to install it.

    :return: the ``sympy`` module.
    :raises ConfigError: if sympy cannot be imported.
    """
    try:
        import sympy
    except ImportError as error:
        raise ConfigError(
            f'the symbolic derivation needs sympy, which cannot be imported ({error}): '
            'pip install sympy (or make, which installs the pinned requirements)') from error
    return sympy


@dataclass(frozen=True, eq=False)
class _SymbolicResult:
    """What every closed-form result has: the joints, the symbols and the named parameters."""

    joint_names: Tuple[str, ...]
    q: tuple
    qd: tuple
    parameters: Mapping[str, Tuple[str, float]]

    @property
    def symbols(self) -> dict:
        """Return every symbol by name (all real): ``sympy.sympify(text, locals=symbols)``."""
        sp = require_sympy()
        table = {str(symbol): symbol for symbol in self.q + self.qd}
        table.update({name: sp.Symbol(name, real=True) for name in self.parameters})
        return table


@dataclass(frozen=True, eq=False)
class SymbolicDynamics(_SymbolicResult):
    """
    Closed-form M(q), C(q, qd) and g(q) of a robot, as sympy immutable matrices (SI units).

    ``mass_matrix`` (N x N) [kg m^2 | kg], ``coriolis_matrix`` (N x N) [kg m^2/s | kg/s] and
    ``gravity_vector`` (N x 1) [N m | N] are expressions in the symbols ``q`` (q1..qN),
    ``qd`` (qd1..qdN) and, with symbolic parameters, those that ``parameters`` maps by name to
    (parameter key, value).
    """

    mass_matrix: object
    coriolis_matrix: object
    gravity_vector: object


@dataclass(frozen=True, eq=False)
class SymbolicJacobians(_SymbolicResult):
    """
    Closed-form link centres of mass and Jacobians (base-frame axes, SI units).

    ``centres_of_mass[i]`` (3 x 1) [m] is p of link i + 1, ``linear[i]`` and ``angular[i]``
    (3 x N) its Jv and Jw; the symbols and ``parameters`` are those of
    :class:`SymbolicDynamics`.
    """

    centres_of_mass: tuple
    linear: tuple
    angular: tuple


def _exact(sp, value: float):
    """Return the rational that ``value`` prints as (0.1 -> 1/10)."""
    value = float(value)
    if value.is_integer():
        return sp.Integer(int(value))
    return sp.Rational(repr(value))


def _snapped(sp, value: float):
    """Return ``value`` exactly, as an integer if it is one up to rounding (cos(pi/2) -> 0)."""
    nearest = round(float(value))
    if abs(value - nearest) <= SNAP_TOLERANCE:
        return sp.Integer(nearest)
    return _exact(sp, value)


@dataclass(frozen=True)
class _JointData:
    """One joint's numbers and parameter symbols, as sympy objects."""

    prismatic: bool
    rotation: list  # origin rotation R(rpy), 3 x 3
    axis: list
    origin: list
    com: list
    inertia: list  # 3 x 3
    scalars: Mapping[str, object]


def _joint_data(sp, model: RobotModel, symbolic: bool):
    """Return the per-joint data, the symbol table and whether a rotation is inexact."""
    table = {}

    def value(name, key, number):
        if number == 0.0:
            return sp.Integer(0)
        if not symbolic:
            return _exact(sp, number)
        table[name] = (key, float(number))
        return sp.Symbol(name, real=True)

    data = []
    for i, joint in enumerate(model.joints):
        index = i + 1
        scalars = {key: value(f'{prefix}{index}', f'{joint.name}.{key}', getattr(joint, key))
                   for key, prefix, _, _ in _SCALAR_PARAMETERS}
        vectors = {}
        for key, prefix, _ in _VECTOR_PARAMETERS:
            vectors[key] = [value(f'{prefix}{axis}{index}', f'{joint.name}.{key}[{position}]',
                                  number)
                            for position, (axis, number) in enumerate(zip('xyz',
                                                                          getattr(joint, key)))]
        inertia = [[sp.Integer(0)] * 3 for _ in range(3)]
        for name, row, col in _INERTIA_ENTRIES:
            inertia[row][col] = inertia[col][row] = value(
                f'I{name[1:]}{index}', f'{joint.name}.inertia.{name}', joint.inertia[row, col])
        data.append(_JointData(
            prismatic=joint.is_prismatic,
            rotation=[[_snapped(sp, number) for number in row]
                      for row in rpy_to_matrix(joint.origin_rpy)],
            axis=[_snapped(sp, number) for number in joint.axis],
            origin=vectors['origin_xyz'], com=vectors['com'], inertia=inertia,
            scalars=scalars))
    inexact = any(not number.is_Integer for joint in data
                  for number in joint.axis + [entry for row in joint.rotation for entry in row])
    return data, table, inexact


class _Algebra:
    """The polynomial ring of the derivation, its normal form and its display form."""

    def __init__(self, sp, model: RobotModel, q, qd, parameter_symbols, chop: bool):
        from sympy.polys.domains import QQ
        from sympy.polys.rings import PolyRing

        self.sp = sp
        self.noise = QQ.from_sympy(_exact(sp, CHOP)) if chop else None
        trig = []
        self.angles = []
        for angle, joint in zip(q, model.joints):
            if not joint.is_prismatic:
                trig += [sp.Dummy(f'sin_{angle}'), sp.Dummy(f'cos_{angle}')]
                self.angles.append(angle)
        self.trig_count = len(trig)
        slides = [angle for angle, joint in zip(q, model.joints) if joint.is_prismatic]
        self.ring = PolyRing(trig + slides + list(qd) + list(parameter_symbols), QQ)
        gens = iter(self.ring.gens)
        self.sin, self.cos, self.slide = {}, {}, {}
        for i, joint in enumerate(model.joints):
            if not joint.is_prismatic:
                self.sin[i], self.cos[i] = next(gens), next(gens)
        for i, joint in enumerate(model.joints):
            if joint.is_prismatic:
                self.slide[i] = next(gens)
        self.velocities = [next(gens) for _ in qd]
        self.basis = [self.sin[i] ** 2 + self.cos[i] ** 2 - 1 for i in self.sin]
        self.fourier_cache = {}

    def element(self, value):
        """Return a sympy number or parameter symbol as a ring element."""
        return self.ring(value)

    def normal(self, polynomial):
        """Return the remainder modulo sin^2 + cos^2 - 1, without noise terms (see CHOP)."""
        if self.basis:
            polynomial = polynomial.rem(self.basis)
        if self.noise is not None and polynomial:
            bound = self.noise * max(abs(coefficient) for coefficient in polynomial.coeffs())
            kept = {monomial: coefficient for monomial, coefficient in polynomial.terms()
                    if abs(coefficient) >= bound}
            if len(kept) < len(polynomial):
                polynomial = self.ring.from_dict(kept)
        return polynomial

    def derivative(self, polynomial, i: int):
        """Return d/dq_i of a normal-form polynomial, in normal form."""
        if i in self.slide:
            return polynomial.diff(self.slide[i])
        return self.normal(self.cos[i] * polynomial.diff(self.sin[i])
                           - self.sin[i] * polynomial.diff(self.cos[i]))

    def _fourier(self, exponents):
        """
        Return [(sin or cos of an integer combination of angles, ring weight)] of a monomial.

        With z = exp(i q): sin q = (z - 1/z) / 2i and cos q = (z + 1/z) / 2, so
        prod_j sin^a_j cos^b_j is (-i)^A 2^-(A + B) times a Laurent polynomial in the z_j with
        binomial coefficients (A = sum a_j, B = sum b_j); z^k and z^-k pair into cos(k.q),
        or sin(k.q) when A is odd.
        """
        if exponents in self.fourier_cache:
            return self.fourier_cache[exponents]
        sp = self.sp
        series = {(): 1}
        for sine, cosine in zip(exponents[0::2], exponents[1::2]):
            powers = {}
            for t in range(sine + 1):
                for u in range(cosine + 1):
                    power = sine + cosine - 2 * (t + u)
                    powers[power] = (powers.get(power, 0)
                                     + (-1) ** t * math.comb(sine, t) * math.comb(cosine, u))
            series = {key + (power,): value * weight for key, value in series.items()
                      for power, weight in powers.items()}
        odd = sum(exponents[0::2]) % 2
        sign = (-1) ** (sum(exponents[0::2]) // 2)
        scale = sp.Rational(sign, 2 ** sum(exponents))
        function = sp.sin if odd else sp.cos
        terms = {}
        for key, value in series.items():
            if value == 0 or next((k for k in key if k), 0) < 0:
                continue  # the pair of z^k is z^-k, counted with it
            angle = sp.Add(*(k * angle for k, angle in zip(key, self.angles)))
            weight, term = (scale * value * (2 if any(key) else 1)
                            * function(angle)).as_coeff_Mul()
            terms[term] = terms.get(term, 0) + weight
        self.fourier_cache[exponents] = [(term, self.ring(weight))
                                         for term, weight in terms.items() if weight != 0]
        return self.fourier_cache[exponents]

    def expression(self, polynomial):
        """Return a sympy expression: sines and cosines of angle sums times coefficients."""
        groups = {}
        for monomial, coefficient in polynomial.terms():
            rest = (0,) * self.trig_count + monomial[self.trig_count:]
            groups.setdefault(monomial[:self.trig_count], {})[rest] = coefficient
        series = {}
        for exponents, rest in groups.items():
            factor = self.ring.from_dict(rest)
            for function, weight in self._fourier(exponents):
                series[function] = series.get(function, self.ring.zero) + factor * weight
        return self.sp.Add(*(self._term(function, coefficient)
                             for function, coefficient in series.items() if coefficient))

    def _term(self, function, polynomial):
        """Return function * polynomial, the polynomial factored if that is cheap."""
        sp = self.sp
        digits = max(len(str(abs(number.numerator))) + len(str(number.denominator))
                     for number in polynomial.coeffs())
        if len(polynomial) > FACTOR_MAX_TERMS or digits > FACTOR_MAX_DIGITS:
            return function * polynomial.as_expr()
        content, factors = polynomial.factor_list()
        # one Mul of all factors: a two-factor Mul would distribute the number over a sum
        return sp.Mul(self.ring.domain.to_sympy(content), function,
                      *(factor.as_expr() ** power for factor, power in factors))


class _Reporter:
    def __init__(self, progress: Progress):
        self.progress = progress
        self.start = time.perf_counter()

    def __call__(self, message: str):
        if self.progress is not None:
            self.progress(f'[{time.perf_counter() - self.start:6.1f} s] {message}')


@dataclass(frozen=True, eq=False)
class _Chain:
    """What every derivation starts from: the symbols, the ring and each joint's motion."""

    q: tuple
    qd: tuple
    table: Mapping[str, Tuple[str, float]]
    algebra: _Algebra
    joints: List[_JointData]
    motions: list  # per joint: (E, shift), frame i in frame i - 1 (ring elements)
    report: _Reporter


def _matmul(left, right):
    return [[sum((row[k] * right[k][col] for k in range(1, len(right))), row[0] * right[0][col])
             for col in range(len(right[0]))] for row in left]


def _transpose(matrix):
    return [list(column) for column in zip(*matrix)]


def _column(vector):
    return [[entry] for entry in vector]


def _rotated(algebra: _Algebra, rotation, vector):
    return [algebra.normal(entry[0]) for entry in _matmul(rotation, _column(vector))]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _chain(model: RobotModel, symbolic_parameters, progress) -> _Chain:
    """Check the arguments and set up the derivation: symbols, ring, joint motions."""
    if not isinstance(model, RobotModel):
        raise TypeError(f'model: expected a RobotModel, got {type(model).__name__}')
    if not isinstance(symbolic_parameters, bool):
        raise TypeError(f'symbolic_parameters: expected True or False, '
                        f'got {symbolic_parameters!r}')
    if progress is not None and not callable(progress):
        raise TypeError(f'progress: expected a function of one string or None, got {progress!r}')
    report = _Reporter(progress)
    if model.dof > LARGE_MODEL_DOF:
        report(f'{model.source}: {model.dof} joints (more than {LARGE_MODEL_DOF}): the '
               'symbolic derivation may take long (minutes to hours)')
    sp = require_sympy()
    dof = model.dof
    q = tuple(sp.Symbol(f'q{index}', real=True) for index in range(1, dof + 1))
    qd = tuple(sp.Symbol(f'qd{index}', real=True) for index in range(1, dof + 1))
    joints, table, inexact = _joint_data(sp, model, symbolic_parameters)
    algebra = _Algebra(sp, model, q, qd, [sp.Symbol(name, real=True) for name in table],
                       chop=inexact)
    zero, one = algebra.ring.zero, algebra.ring.one
    motions = []
    for i, joint in enumerate(joints):
        fixed = [[algebra.element(entry) for entry in row] for row in joint.rotation]
        axis = [algebra.element(entry) for entry in joint.axis]
        shift = [algebra.element(entry) for entry in joint.origin]
        if joint.prismatic:
            slide = algebra.slide[i]
            shift = [a + b[0] * slide for a, b in zip(shift, _matmul(fixed, _column(axis)))]
            motions.append((fixed, shift))
            continue
        sine, cosine = algebra.sin[i], algebra.cos[i]
        cross = [[zero, -axis[2], axis[1]], [axis[2], zero, -axis[0]], [-axis[1], axis[0], zero]]
        # Rodrigues' formula: Rot(a, q) = cos q I + sin q [a]x + (1 - cos q) a a^T
        turn = [[(cosine if row == col else zero) + sine * cross[row][col]
                 + (one - cosine) * axis[row] * axis[col] for col in range(3)]
                for row in range(3)]
        motions.append(([[algebra.normal(entry) for entry in row]
                         for row in _matmul(fixed, turn)], shift))
    return _Chain(q=q, qd=qd, table=MappingProxyType(dict(table)), algebra=algebra,
                  joints=joints, motions=motions, report=report)


def _base_kinematics(chain: _Chain):
    """Return each link's centre of mass p_i and joint axis z_i (None if prismatic), base axes."""
    algebra = chain.algebra
    zero, one = algebra.ring.zero, algebra.ring.one
    rotation = [[one if row == col else zero for col in range(3)] for row in range(3)]
    origin = [zero] * 3
    centres, axes = [], []
    for joint, (turn, shift) in zip(chain.joints, chain.motions):
        origin = [algebra.normal(a + b[0]) for a, b in zip(origin,
                                                           _matmul(rotation, _column(shift)))]
        rotation = [[algebra.normal(entry) for entry in row] for row in _matmul(rotation, turn)]
        com = [algebra.element(entry) for entry in joint.com]
        centres.append([algebra.normal(a + b[0])
                        for a, b in zip(origin, _matmul(rotation, _column(com)))])
        axis = _column([algebra.element(entry) for entry in joint.axis])
        # z_i = R_{i-1} R(rpy_i) a_i = R_i a_i: the turn about a_i leaves a_i in place
        axes.append(None if joint.prismatic else [algebra.normal(entry[0])
                                                  for entry in _matmul(rotation, axis)])
    return centres, axes


def _local_jacobians(chain: _Chain):
    """
    Return each link's Jv_i and Jw_i in its own frame i: (R_i^T Jv_i, R_i^T Jw_i).

    M is frame-invariant, and in frame i column j depends on q_{j+1}..q_i only, so these are far
    shorter than the base-frame Jacobians: R_i^T z_j = E_i^T (R_{i-1}^T z_j) and
    R_i^T (o_i - o_j) = E_i^T (R_{i-1}^T (o_{i-1} - o_j) + shift_i), E_i = R_{i-1}^T R_i.
    """
    algebra = chain.algebra
    zero = algebra.ring.zero
    dof = len(chain.joints)
    axes, offsets, jacobians = [], [], []
    for i, (joint, (turn, shift)) in enumerate(zip(chain.joints, chain.motions)):
        back = _transpose(turn)
        axes = [_rotated(algebra, back, axis) for axis in axes]
        axes.append([algebra.element(entry) for entry in joint.axis])
        offsets = [_rotated(algebra, back, [a + b for a, b in zip(offset, shift)])
                   for offset in offsets]
        offsets.append([zero] * 3)
        com = [algebra.element(entry) for entry in joint.com]
        linear = [[zero] * dof for _ in range(3)]
        angular = [[zero] * dof for _ in range(3)]
        for j in range(i + 1):
            if chain.joints[j].prismatic:
                column = axes[j]
            else:
                column = _cross(axes[j], [a + b for a, b in zip(offsets[j], com)])
                for row in range(3):
                    angular[row][j] = axes[j][row]
            for row in range(3):
                linear[row][j] = algebra.normal(column[row])
        jacobians.append((linear, angular))
    return jacobians


def symbolic_dynamics(model: RobotModel, symbolic_parameters: bool = False,
                      progress: Progress = None) -> SymbolicDynamics:
    """
    Derive the closed-form M(q), C(q, qd) and g(q) of a robot (method: the module docstring).

    :param model: the robot.
    :param symbolic_parameters: make masses, lengths and inertias named symbols (names: the
        module docstring); otherwise they are the model's numbers, exactly.
    :param progress: a function that receives one line of text per stage and, first, a
        warning for more than ``LARGE_MODEL_DOF`` joints; or None.
    :return: a :class:`SymbolicDynamics`.
    :raises ConfigError: if sympy is missing.
    :raises TypeError: if an argument has the wrong type.
    """
    chain = _chain(model, symbolic_parameters, progress)
    algebra, report = chain.algebra, chain.report
    sp = algebra.sp
    dof = model.dof
    zero = algebra.ring.zero

    report(f'deriving M ({dof} x {dof}) from the link Jacobians')
    mass = [[zero] * dof for _ in range(dof)]
    for joint, (linear, angular) in zip(chain.joints, _local_jacobians(chain)):
        link_mass = algebra.element(joint.scalars['mass'])
        inertia = [[algebra.element(entry) for entry in row] for row in joint.inertia]
        rotational = _matmul(_transpose(angular), _matmul(inertia, angular))
        translational = _matmul(_transpose(linear), linear)
        for i in range(dof):
            for j in range(i, dof):
                mass[i][j] += link_mass * translational[i][j] + rotational[i][j]
    for i, joint in enumerate(chain.joints):
        for key, _, _, diagonal in _SCALAR_PARAMETERS:
            if diagonal:
                mass[i][i] += algebra.element(joint.scalars[key])
    for i in range(dof):
        for j in range(i, dof):
            mass[i][j] = mass[j][i] = algebra.normal(mass[i][j])

    report(f'deriving C ({dof} x {dof}) from the Christoffel symbols of M')
    slopes = [[[algebra.derivative(mass[i][j], k) for j in range(dof)] for i in range(dof)]
              for k in range(dof)]
    half = algebra.element(sp.Rational(1, 2))
    coriolis = [[algebra.normal(half * sum(
        ((slopes[k][i][j] + slopes[j][i][k] - slopes[i][j][k]) * algebra.velocities[k]
         for k in range(dof)), zero)) for j in range(dof)] for i in range(dof)]

    report(f'deriving g ({dof}) from the potential energy')
    centres, _ = _base_kinematics(chain)
    gravity = [algebra.element(_exact(sp, value)) for value in model.gravity]
    potential = zero
    for joint, centre in zip(chain.joints, centres):
        potential -= algebra.element(joint.scalars['mass']) * sum(
            (centre[row] * gravity[row] for row in range(3)), zero)
    weight = [algebra.derivative(algebra.normal(potential), j) for j in range(dof)]

    report('writing M, C and g as sums of sines and cosines')
    result = SymbolicDynamics(
        joint_names=model.joint_names, q=chain.q, qd=chain.qd, parameters=chain.table,
        mass_matrix=_immutable(sp, algebra, mass, symmetric=True),
        coriolis_matrix=_immutable(sp, algebra, coriolis),
        gravity_vector=_immutable(sp, algebra, _column(weight)))
    report('done')
    return result


def _immutable(sp, algebra: _Algebra, rows, symmetric: bool = False):
    expressions = {}
    for i, row in enumerate(rows):
        for j, entry in enumerate(row):
            if symmetric and j < i:
                expressions[i, j] = expressions[j, i]
            else:
                expressions[i, j] = algebra.expression(entry)
    return sp.ImmutableMatrix(len(rows), len(rows[0]),
                              lambda i, j: expressions[int(i), int(j)])


def symbolic_jacobians(model: RobotModel, symbolic_parameters: bool = False,
                       progress: Progress = None) -> SymbolicJacobians:
    """
    Derive each link's closed-form centre of mass p_i and Jacobians Jv_i, Jw_i (base axes).

    Jv_i = dp_i/dq, column j of Jw_i the base-frame axis z_j of a revolute joint j <= i, else
    zero (Spong et al. 2006, sec. 4.6), as the seed document lists them.

    :param model: the robot.
    :param symbolic_parameters: as for :func:`symbolic_dynamics`.
    :param progress: as for :func:`symbolic_dynamics`.
    :return: a :class:`SymbolicJacobians`.
    :raises ConfigError: if sympy is missing.
    :raises TypeError: if an argument has the wrong type.
    """
    chain = _chain(model, symbolic_parameters, progress)
    algebra, report = chain.algebra, chain.report
    sp = algebra.sp
    dof = model.dof
    zero = algebra.ring.zero
    report(f'deriving the link Jacobians ({dof} links)')
    centres, axes = _base_kinematics(chain)
    linear = [[[algebra.derivative(entry, j) for j in range(dof)] for entry in centre]
              for centre in centres]
    angular = [[[axes[j][row] if j <= i and axes[j] is not None else zero for j in range(dof)]
                for row in range(3)] for i in range(dof)]
    report('writing the Jacobians as sums of sines and cosines')
    result = SymbolicJacobians(
        joint_names=model.joint_names, q=chain.q, qd=chain.qd, parameters=chain.table,
        centres_of_mass=tuple(_immutable(sp, algebra, _column(centre)) for centre in centres),
        linear=tuple(_immutable(sp, algebra, rows) for rows in linear),
        angular=tuple(_immutable(sp, algebra, rows) for rows in angular))
    report('done')
    return result


def _decimal(sp, number):
    """Return a Float that shows ``number`` exactly if it is a decimal that short, else None."""
    rest, twos, fives = number.q, 0, 0
    while rest % 2 == 0:
        rest, twos = rest // 2, twos + 1
    while rest % 5 == 0:
        rest, fives = rest // 5, fives + 1
    if rest != 1:
        return None
    scale = max(twos, fives)
    digits = number.p * 10 ** scale // number.q
    if len(str(abs(digits))) > DISPLAY_DIGITS:
        return None
    return sp.Float(str(Decimal(digits).scaleb(-scale)), '')


def _readable(sp, expr):
    """Return ``expr`` with its rationals as decimals: exact when short, else DISPLAY_DIGITS."""
    replacements = {}
    for number in expr.atoms(sp.Rational):
        if number.is_Integer:
            continue
        decimal = _decimal(sp, number)
        if decimal is not None:
            replacements[number] = decimal
        elif len(str(abs(number.p))) + len(str(number.q)) > DISPLAY_DIGITS:
            replacements[number] = sp.Float(number, DISPLAY_DIGITS)
    return expr.xreplace(replacements)


def _expect(result, kind):
    if not isinstance(result, kind):
        raise TypeError(f'result: expected a {kind.__name__}, got {type(result).__name__}')


def _index(i: int, j: Optional[int], dof: int) -> str:
    """Return the 1-based subscript of an entry: '12', or '1,12' beyond nine joints."""
    if j is None:
        return str(i + 1)
    return f'{i + 1}{j + 1}' if dof < 10 else f'{i + 1},{j + 1}'


def _unit(key: str) -> str:
    kind = key.split('.', 1)[1]
    return _UNITS[kind.split('[', 1)[0].split('.', 1)[0]]


def _legend(result) -> List[str]:
    dof = len(result.joint_names)
    lines = ['joints: ' + ', '.join(f'q{i + 1} = {name}' for i, name in enumerate(
        result.joint_names)) + f' (q1..q{dof} [rad | m], qd1..qd{dof} [rad/s | m/s])']
    if result.parameters:
        lines.append('parameters (symbol = value [unit]: key):')
        lines += [f'  {name} = {value!r} [{_unit(key)}]: {key}'
                  for name, (key, value) in result.parameters.items()]
    return lines


def _entries(sp, name: str, matrix, symmetric: bool = False):
    """Return (label, entry) of the non-zero entries, the upper triangle only if symmetric."""
    dof = matrix.rows
    column = matrix.cols == 1
    return [(f'{name}{_index(i, None if column else j, dof)}', matrix[i, j])
            for i in range(matrix.rows) for j in range(i if symmetric else 0, matrix.cols)
            if matrix[i, j] != 0]


def _entry_lines(sp, title: str, entries) -> List[str]:
    lines = [title]
    lines += [f'{label} = {sp.sstr(_readable(sp, entry))}' for label, entry in entries]
    if not entries:
        lines.append('(every entry is 0)')
    return lines


def dynamics_text(result: SymbolicDynamics) -> str:
    """
    Return M, C and g as text, one entry a line (``C12 = ...``) as the seed document prints C.

    Entries that are 0 are left out (and M's lower triangle, equal to the upper); rationals
    show as decimals (:data:`DISPLAY_DIGITS`). Units as in :class:`SymbolicDynamics`.

    :param result: from :func:`symbolic_dynamics`.
    :return: the text, lines joined by newlines (no trailing newline).
    :raises TypeError: if ``result`` is not a :class:`SymbolicDynamics`.
    """
    _expect(result, SymbolicDynamics)
    sp = require_sympy()
    lines = _legend(result)
    lines += _entry_lines(sp, 'M (symmetric: Mji = Mij; entries not listed are 0):',
                          _entries(sp, 'M', result.mass_matrix, symmetric=True))
    lines += _entry_lines(sp, 'C (entries not listed are 0):',
                          _entries(sp, 'C', result.coriolis_matrix))
    lines += _entry_lines(sp, 'g (entries not listed are 0):',
                          _entries(sp, 'g', result.gravity_vector))
    return '\n'.join(lines)


def _latex_names(result) -> dict:
    sp = require_sympy()
    names = {}
    for symbol in result.q:
        names[symbol] = f'q_{{{str(symbol)[1:]}}}'
    for symbol in result.qd:
        names[symbol] = f'\\dot{{q}}_{{{str(symbol)[2:]}}}'
    for name in result.parameters:
        head = name.rstrip('0123456789')
        index = name[len(head):]
        if head == 'm':
            text = f'm_{{{index}}}'
        elif head.startswith('I'):
            text = f'I_{{{head[1:]},{index}}}'
        else:
            text = f'{head[0]}_{{{head[1:]},{index}}}'
        names[sp.Symbol(name, real=True)] = text
    return names


def _latex_lines(sp, result, entries) -> List[str]:
    names = _latex_names(result)
    rows = [f'{label[0]}_{{{label[1:]}}} &= '
            f'{sp.latex(_readable(sp, entry), symbol_names=names)}' for label, entry in entries]
    return ['\\begin{align*}', ' \\\\\n'.join(rows), '\\end{align*}']


def _latex_comments(result) -> List[str]:
    return ['% ' + line for line in _legend(result)]


def dynamics_latex(result: SymbolicDynamics) -> str:
    r"""
    Return the non-zero entries of M (upper triangle), C and g as a LaTeX ``align*`` block.

    Symbols print as q_{i}, \dot{q}_{i}, m_{i}, o_{x,i}, c_{x,i}, I_{xx,i}; the legend leads
    as ``%`` comments.

    :param result: from :func:`symbolic_dynamics`.
    :return: the LaTeX text (no trailing newline).
    :raises TypeError: if ``result`` is not a :class:`SymbolicDynamics`.
    """
    _expect(result, SymbolicDynamics)
    sp = require_sympy()
    entries = (_entries(sp, 'M', result.mass_matrix, symmetric=True)
               + _entries(sp, 'C', result.coriolis_matrix)
               + _entries(sp, 'g', result.gravity_vector))
    return '\n'.join(_latex_comments(result) + _latex_lines(sp, result, entries))


def _symbols_dict(result) -> dict:
    return {'q': [str(symbol) for symbol in result.q],
            'qd': [str(symbol) for symbol in result.qd],
            'parameters': {name: {'key': key, 'value': value}
                           for name, (key, value) in result.parameters.items()}}


def _strings(matrix) -> list:
    return [[str(matrix[i, j]) for j in range(matrix.cols)] for i in range(matrix.rows)]


def dynamics_dict(result: SymbolicDynamics) -> dict:
    """
    Return M, C and g as nested lists of strings (``str`` of each exact entry), ready for JSON.

    ``sympy.sympify(text, locals=result.symbols)`` gives back an expression equal to the entry
    (their difference expands to 0; sympify regroups numbers, 981*(a + b) into 981*a + 981*b).
    The symbols are real: without ``locals``, sympify makes symbols of the same names without
    that assumption, which sympy treats as different symbols.

    :param result: from :func:`symbolic_dynamics`.
    :return: ``{'joint_names', 'M' (N x N), 'C' (N x N), 'g' (N), 'symbols': {'q', 'qd',
        'parameters': {name: {'key', 'value'}}}}``.
    :raises TypeError: if ``result`` is not a :class:`SymbolicDynamics`.
    """
    _expect(result, SymbolicDynamics)
    return {'joint_names': list(result.joint_names),
            'M': _strings(result.mass_matrix),
            'C': _strings(result.coriolis_matrix),
            'g': [row[0] for row in _strings(result.gravity_vector)],
            'symbols': _symbols_dict(result)}


def _row_text(sp, matrix) -> List[str]:
    return ['[ ' + ', '.join(sp.sstr(_readable(sp, matrix[i, j])) for j in range(matrix.cols))
            + ']' for i in range(matrix.rows)]


def jacobians_text(result: SymbolicJacobians) -> str:
    """
    Return each link's p_i, Jv_i and Jw_i as text, in the seed document's layout.

    ``p1 = [x, y, z]`` then ``J1v =`` and ``J1w =`` with one bracketed row per line; base-frame
    axes, m and rad.

    :param result: from :func:`symbolic_jacobians`.
    :return: the text, lines joined by newlines (no trailing newline).
    :raises TypeError: if ``result`` is not a :class:`SymbolicJacobians`.
    """
    _expect(result, SymbolicJacobians)
    sp = require_sympy()
    lines = _legend(result)
    for i, (centre, linear, angular) in enumerate(zip(result.centres_of_mass, result.linear,
                                                      result.angular)):
        index = i + 1
        lines.append(f'p{index} = ' + _row_text(sp, centre.T)[0])
        lines += [f'J{index}v ='] + _row_text(sp, linear)
        lines += [f'J{index}w ='] + _row_text(sp, angular)
    return '\n'.join(lines)


def jacobians_latex(result: SymbolicJacobians) -> str:
    """
    Return each link's p_i, Jv_i and Jw_i as matrices in a LaTeX ``align*`` block.

    :param result: from :func:`symbolic_jacobians`.
    :return: the LaTeX text (no trailing newline).
    :raises TypeError: if ``result`` is not a :class:`SymbolicJacobians`.
    """
    _expect(result, SymbolicJacobians)
    sp = require_sympy()
    names = _latex_names(result)
    rows = []
    for i, matrices in enumerate(zip(result.centres_of_mass, result.linear, result.angular)):
        for label, matrix in zip(('p_{', 'J_{v,', 'J_{\\omega,'), matrices):
            readable = matrix.applyfunc(lambda entry: _readable(sp, entry))
            rows.append(f'{label}{i + 1}}} &= {sp.latex(readable, symbol_names=names)}')
    return '\n'.join(_latex_comments(result)
                     + ['\\begin{align*}', ' \\\\\n'.join(rows), '\\end{align*}'])


def jacobians_dict(result: SymbolicJacobians) -> dict:
    """
    Return each link's p_i, Jv_i and Jw_i as nested lists of strings, ready for JSON.

    :param result: from :func:`symbolic_jacobians`.
    :return: ``{'joint_names', 'links': [{'joint', 'com' (3), 'Jv' (3 x N), 'Jw' (3 x N)}],
        'symbols'}`` (``symbols`` as in :func:`dynamics_dict`).
    :raises TypeError: if ``result`` is not a :class:`SymbolicJacobians`.
    """
    _expect(result, SymbolicJacobians)
    links = [{'joint': name, 'com': [row[0] for row in _strings(centre)],
              'Jv': _strings(linear), 'Jw': _strings(angular)}
             for name, centre, linear, angular in zip(
                 result.joint_names, result.centres_of_mass, result.linear, result.angular)]
    return {'joint_names': list(result.joint_names), 'links': links,
            'symbols': _symbols_dict(result)}
