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
Joint-torque regressor of a serial chain: tau = Y(q, qd, qdd) pi, linear in the parameters pi.

Legend (SI units): N joints, P = 13 N parameters; q, qd, qdd joint positions, velocities and
accelerations [rad, rad/s, rad/s^2 | m, m/s, m/s^2]; tau efforts [N m | N]. For link j (the
link that joint j carries, with the model's payload merged into it if it carries one), in the
frame of joint j: m mass [kg], c centre of mass [m], h = m c first moment [kg m],
I = I_c + m (|c|^2 E - c c^T) inertia about the joint-frame origin [kg m^2] (parallel-axis
theorem; I_c about the CoM as in the model, E the 3x3 identity). Joint i's drive: armature J_i
[kg m^2 | kg], viscous friction F_v,i [N m s/rad | N s/m], Coulomb friction F_c,i [N m | N]
smoothed by tanh(qd_i / s_i), s_i the joint's smoothing velocity [rad/s | m/s]: the friction
model of :mod:`inverse_dynamics.mathematics.model`, so that Y pi is exactly what
:func:`inverse_dynamics.mathematics.dynamics.inverse_dynamics` returns.

Parameter vector (Pinocchio's ``Inertia.toDynamicParameters`` for each link, then the
drives), joints numbered 0 .. N - 1 in model order::

    pi = [pi_0, ..., pi_{N-1}, a_0, ..., a_{N-1}]
    pi_j = [m, h_x, h_y, h_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]    at pi[10 j : 10 j + 10]
    a_i = [J_i, F_v,i, F_c,i]                                     at pi[10 N + 3 i : ... + 3]

Gravity is included, as in the RNEA, as a base acceleration -g: tau = Y pi exactly.

Derivation (Atkeson, An, Hollerbach 1986, Int. J. Robotics Research 5(3); Khalil and Dombre
2002; Featherstone 2008, ch. 2): with w_j, dw_j the angular velocity and acceleration of link j
and a_j the (classical) linear acceleration of its frame origin O_j, all in frame j, the
Newton-Euler force and moment about O_j that the link needs are linear in pi_j::

    f_j = m a_j + dw_j x h + w_j x (w_j x h)
    n_j = I dw_j + w_j x (I w_j) + h x a_j        i.e.  (n_j, f_j) = A(w_j, dw_j, a_j) pi_j

with A a 6x10 matrix (in spatial form, I a + v x* I v = A pi_j). Joint i transmits the
wrenches of links j >= i: tau_i = sum_{j >= i} S_i^T (X_ij)^T A_j pi_j, with X_ij the motion
transform from frame i to frame j, so that (X_ij)^T carries a wrench from frame j to frame i.
Since S_i^T (X_ij)^T = (X_ij S_i)^T, the block (row i, link j) of Y is s_ij^T A_j, with
s_ij = X_ij S_i = (u, t) joint i's unit motion carried into frame j (u angular velocity, t
linear velocity of O_j, per unit qd_i); it is zero for j < i. In closed form::

    Y[i, m]     = t . a_j
    Y[i, h]     = t x dw_j + (t . w_j) w_j - |w_j|^2 t + a_j x u
    Y[i, I_ab]  = coefficients of I in u . (I dw_j) + (u x w_j) . (I w_j)

The motions start as (z_i, 0) for a revolute and (0, z_i) for a prismatic joint (z_i the unit
axis) and go from frame k - 1 to frame k as u <- R_k^T u, t <- R_k^T (t + u x p_k) (R_k, p_k
the rotation and origin of frame k in frame k - 1, from the dynamics' own ``_frames``). One
forward pass computes w_j, dw_j, a_j (as in :mod:`inverse_dynamics.mathematics.dynamics`) and the
blocks; there is no backward pass. Cost O(N^2) per sample. The drive columns of row i are qdd_i,
qd_i and tanh(qd_i / s_i).

The kernels are compiled by numba (cached on disk after the first run); the public functions
check the array shapes, because the kernels trust them.
"""

import math
from typing import Tuple
import weakref

from inverse_dynamics.mathematics.compilation import argument_type, register_kernels
from inverse_dynamics.mathematics.dynamics import _samples, _vector, inverse_dynamics, prepare
from inverse_dynamics.mathematics.kernels import _cross, _frames, _rotate_back
from inverse_dynamics.mathematics.model import (
    combine_bodies, ConfigError, make_joint, make_model, model_from_parameters, RobotModel)
from numba import njit, types
import numpy as np

LINK_PARAMETER_NAMES = ('m', 'mcx', 'mcy', 'mcz', 'ixx', 'ixy', 'iyy', 'ixz', 'iyz', 'izz')
ACTUATOR_PARAMETER_NAMES = ('armature', 'viscous', 'coulomb')
LINK_PARAMETERS = len(LINK_PARAMETER_NAMES)
ACTUATOR_PARAMETERS = len(ACTUATOR_PARAMETER_NAMES)
# The source that model_from_parameter_vector's models and error messages name.
PARAMETER_VECTOR_SOURCE = 'parameter vector'
# pi_j[4:10] in Pinocchio's order, as (row, column) of the 3x3 inertia about the origin.
_INERTIA_ENTRIES = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))
_MODEL_INERTIA_KEYS = {(0, 0): 'ixx', (0, 1): 'ixy', (0, 2): 'ixz', (1, 1): 'iyy',
                       (1, 2): 'iyz', (2, 2): 'izz'}

_JIT = {'cache': True}


@njit(**_JIT)
def _regressor(packed, axis, prismatic, gravity, smoothing, q, qd, qdd, rot, pos, motion, out):
    """
    Fill ``out`` (N x 13 N) with the regressor at one sample.

    rot (N x 3 x 3), pos (N x 3) and motion (N x 6: joint i's unit motion u, t in the current
    link frame) are scratch arrays, passed in so that the batch loop allocates nothing.
    """
    n = q.shape[0]
    out[:, :] = 0.0
    _frames(packed, q, rot, pos)
    wx = wy = wz = 0.0
    bx = by = bz = 0.0  # dw, the angular acceleration
    lx, ly, lz = -gravity[0], -gravity[1], -gravity[2]
    for j in range(n):
        zx, zy, zz = axis[j, 0], axis[j, 1], axis[j, 2]
        rot_j = rot[j]
        px, py, pz = pos[j, 0], pos[j, 1], pos[j, 2]

        # the link's kinematics, as in the RNEA's forward pass
        tx, ty, tz = _cross(bx, by, bz, px, py, pz)
        sx, sy, sz = _cross(wx, wy, wz, px, py, pz)
        sx, sy, sz = _cross(wx, wy, wz, sx, sy, sz)
        lx, ly, lz = _rotate_back(rot_j, lx + tx + sx, ly + ty + sy, lz + tz + sz)
        wx, wy, wz = _rotate_back(rot_j, wx, wy, wz)
        bx, by, bz = _rotate_back(rot_j, bx, by, bz)
        cx, cy, cz = _cross(wx, wy, wz, zx, zy, zz)
        if prismatic[j]:
            lx += zx * qdd[j] + 2.0 * cx * qd[j]
            ly += zy * qdd[j] + 2.0 * cy * qd[j]
            lz += zz * qdd[j] + 2.0 * cz * qd[j]
        else:
            bx += zx * qdd[j] + cx * qd[j]
            by += zy * qdd[j] + cy * qd[j]
            bz += zz * qdd[j] + cz * qd[j]
            wx += zx * qd[j]
            wy += zy * qd[j]
            wz += zz * qd[j]

        # the ancestors' unit motions, carried into this frame
        for i in range(j):
            ux, uy, uz = motion[i, 0], motion[i, 1], motion[i, 2]
            cx, cy, cz = _cross(ux, uy, uz, px, py, pz)
            motion[i, 0], motion[i, 1], motion[i, 2] = _rotate_back(rot_j, ux, uy, uz)
            motion[i, 3], motion[i, 4], motion[i, 5] = _rotate_back(
                rot_j, motion[i, 3] + cx, motion[i, 4] + cy, motion[i, 5] + cz)
        if prismatic[j]:
            motion[j, 0] = motion[j, 1] = motion[j, 2] = 0.0
            motion[j, 3], motion[j, 4], motion[j, 5] = zx, zy, zz
        else:
            motion[j, 0], motion[j, 1], motion[j, 2] = zx, zy, zz
            motion[j, 3] = motion[j, 4] = motion[j, 5] = 0.0

        spin = wx * wx + wy * wy + wz * wz
        col = 10 * j
        for i in range(j + 1):
            ux, uy, uz = motion[i, 0], motion[i, 1], motion[i, 2]
            tx, ty, tz = motion[i, 3], motion[i, 4], motion[i, 5]
            row = out[i]
            row[col] = tx * lx + ty * ly + tz * lz
            along = tx * wx + ty * wy + tz * wz
            cx, cy, cz = _cross(tx, ty, tz, bx, by, bz)
            sx, sy, sz = _cross(lx, ly, lz, ux, uy, uz)
            row[col + 1] = cx + along * wx - spin * tx + sx
            row[col + 2] = cy + along * wy - spin * ty + sy
            row[col + 3] = cz + along * wz - spin * tz + sz
            rx, ry, rz = _cross(ux, uy, uz, wx, wy, wz)
            row[col + 4] = bx * ux + wx * rx
            row[col + 5] = by * ux + bx * uy + wy * rx + wx * ry
            row[col + 6] = by * uy + wy * ry
            row[col + 7] = bz * ux + bx * uz + wz * rx + wx * rz
            row[col + 8] = bz * uy + by * uz + wz * ry + wy * rz
            row[col + 9] = bz * uz + wz * rz

    actuators = 10 * n
    for i in range(n):
        out[i, actuators + 3 * i] = qdd[i]
        out[i, actuators + 3 * i + 1] = qd[i]
        out[i, actuators + 3 * i + 2] = math.tanh(qd[i] / smoothing[i])


@njit(cache=True, nogil=True)  # long-running: other Python threads may go on meanwhile
def _regressor_batch(packed, axis, prismatic, gravity, smoothing, q, qd, qdd, out):
    n = q.shape[1]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    motion = np.empty((n, 6))
    for k in range(q.shape[0]):
        _regressor(packed, axis, prismatic, gravity, smoothing, q[k], qd[k], qdd[k], rot, pos,
                   motion, out[k])


# The kernels' view of a model, kept per model (RobotModel is immutable): building it takes
# about three times as long as a whole 6-joint regressor call. The packed rows are the
# dynamics' own (``_frames`` reads them); axes, joint types and smoothing velocities are passed
# as arrays of their own, so that this file depends on no column of that layout.
_CHAINS = weakref.WeakKeyDictionary()


def _chain(model: RobotModel):
    chain = _CHAINS.get(model)
    if chain is None:
        chain = (prepare(model).packed,
                 np.array([joint.axis for joint in model.joints]),
                 np.array([joint.is_prismatic for joint in model.joints]),
                 np.array(model.gravity, dtype=np.float64))
        _CHAINS[model] = chain
    return chain


def _smoothing(model: RobotModel, smoothing_velocity) -> np.ndarray:
    if smoothing_velocity is None:
        return np.array([joint.smoothing_velocity for joint in model.joints])
    smoothing = _vector(model, 'smoothing_velocity', smoothing_velocity)
    if not np.all(np.isfinite(smoothing) & (smoothing > 0.0)):
        raise ValueError(f'smoothing_velocity: must be finite and > 0 [rad/s | m/s], got '
                         f'{smoothing.tolist()}')
    return smoothing


# numba's disk cache keys a kernel on the file that defines it, but the kernels above hold
# compiled copies of the dynamics' _frames, _cross and _rotate_back: after an edit of
# dynamics.py (its packed layout, say) their cached code would be stale. The first call in a
# process therefore compares Y pi with the RNEA on a fixed chain and recompiles on a mismatch.
_CHECKED = []


def _checked_kernels():
    if _CHECKED:
        return
    model = make_model([
        make_joint('a', 'revolute', (0.3, -0.5, 0.8), 1.3, origin_xyz=(0.1, -0.2, 0.3),
                   origin_rpy=(0.4, -0.3, 0.2), com=(0.05, 0.1, -0.2),
                   inertia={'ixx': 0.2, 'iyy': 0.3, 'izz': 0.4, 'ixy': 0.01}, armature=0.1,
                   viscous_friction=0.2, coulomb_friction=0.3),
        make_joint('b', 'prismatic', (-0.2, 0.6, 0.1), 0.7, origin_xyz=(0.3, 0.1, -0.1),
                   origin_rpy=(-0.2, 0.5, 0.1), com=(0.2, -0.1, 0.1),
                   inertia={'ixx': 0.1, 'iyy': 0.2, 'izz': 0.15, 'iyz': -0.01},
                   viscous_friction=0.5, smoothing_velocity=0.5),
    ], gravity=(0.5, -3.0, -9.0), source='<regressor check>')
    q, qd, qdd = np.array([0.7, 0.2]), np.array([-0.4, 0.9]), np.array([1.1, -0.6])
    expected = inverse_dynamics(model, q, qd, qdd)
    for attempt in range(2):
        regressor = _batch(model, q[None], qd[None], qdd[None], _smoothing(model, None))[0]
        if np.allclose(regressor @ model_to_parameter_vector(model), expected, rtol=1e-12,
                       atol=1e-12):
            _CHECKED.append(True)
            return
        if attempt == 0:
            _regressor.recompile()
            _regressor_batch.recompile()
    raise RuntimeError('the compiled regressor disagrees with the RNEA even after recompiling '
                       '(delete the __pycache__ directories of inverse_dynamics)')


def _batch(model: RobotModel, q, qd, qdd, smoothing) -> np.ndarray:
    out = np.empty((q.shape[0], model.dof, parameter_count(model)))
    _regressor_batch(*_chain(model), smoothing, q, qd, qdd, out)
    return out


register_kernels('regressor', {_regressor_batch: (
    argument_type(2), argument_type(2), argument_type(1, types.boolean), argument_type(1),
    argument_type(1), argument_type(2), argument_type(2), argument_type(2),
    argument_type(3, writable=True))})


def parameter_count(model: RobotModel) -> int:
    """
    Return P, the length of the parameter vector: 10 per link and 3 per drive.

    :param model: the robot.
    :return: 13 N for N joints.
    """
    return (LINK_PARAMETERS + ACTUATOR_PARAMETERS) * model.dof


def parameter_names(model: RobotModel) -> Tuple[str, ...]:
    """
    Return the names of the entries of pi, in order (the columns of the regressor).

    ``<joint>.m`` [kg], ``<joint>.mcx`` ... ``.mcz`` [kg m], ``<joint>.ixx``, ``.ixy``,
    ``.iyy``, ``.ixz``, ``.iyz``, ``.izz`` [kg m^2] (about the joint-frame origin, unlike the
    model's ``<joint>.inertia.*`` about the CoM) for every link, then ``<joint>.armature``
    [kg m^2 | kg], ``<joint>.viscous`` [N m s/rad | N s/m], ``<joint>.coulomb`` [N m | N] for
    every joint.

    :param model: the robot.
    :return: a tuple of P strings.
    """
    return tuple(
        [f'{name}.{key}' for name in model.joint_names for key in LINK_PARAMETER_NAMES]
        + [f'{name}.{key}' for name in model.joint_names for key in ACTUATOR_PARAMETER_NAMES])


def torque_regressor(model: RobotModel, q, qd, qdd, smoothing_velocity=None) -> np.ndarray:
    """
    Return the regressor Y(q, qd, qdd) with tau = Y pi (gravity and friction included).

    :param model: the robot (its kinematics, gravity and smoothing velocities; its inertial
        and drive values are not used).
    :param q: joint positions [rad | m], model joint order.
    :param qd: joint velocities [rad/s | m/s].
    :param qdd: joint accelerations [rad/s^2 | m/s^2].
    :param smoothing_velocity: per joint s_i [rad/s | m/s] of the Coulomb column
        tanh(qd_i / s_i); ``None`` for each joint's ``smoothing_velocity``.
    :return: Y, shape (N, 13 N), columns as :func:`parameter_names` (row i in [N m | N] per
        unit of each parameter).
    """
    q, qd, qdd = (_vector(model, name, value)
                  for name, value in (('q', q), ('qd', qd), ('qdd', qdd)))
    smoothing = _smoothing(model, smoothing_velocity)
    _checked_kernels()
    return _batch(model, q[None], qd[None], qdd[None], smoothing)[0]


def torque_regressor_batch(model: RobotModel, q, qd, qdd, smoothing_velocity=None):
    """
    Return the regressor of many samples at once (one compiled loop; no Python per sample).

    The result has shape (samples, N, P), so ``Y[k] @ pi`` is sample k's tau, and
    ``Y.reshape(-1, P)`` (a view, no copy) stacks the rows sample by sample, in the order of
    ``tau.reshape(-1)`` for tau of shape (samples, N) as :func:`inverse_dynamics_batch` returns
    it: the least-squares system of an identification is
    ``np.linalg.lstsq(Y.reshape(-1, P), tau.reshape(-1))``.

    :param model: the robot.
    :param q: joint positions, shape (samples, N) [rad | m].
    :param qd: joint velocities, shape (samples, N) [rad/s | m/s].
    :param qdd: joint accelerations, shape (samples, N) [rad/s^2 | m/s^2].
    :param smoothing_velocity: per joint s_i [rad/s | m/s]; ``None`` for each joint's own.
    :return: Y, shape (samples, N, 13 N).
    """
    q, qd, qdd = (_samples(model, name, value)
                  for name, value in (('q', q), ('qd', qd), ('qdd', qdd)))
    if not q.shape == qd.shape == qdd.shape:
        raise ValueError(f'q, qd, qdd: shapes differ: {q.shape}, {qd.shape}, {qdd.shape}')
    smoothing = _smoothing(model, smoothing_velocity)
    _checked_kernels()
    return _batch(model, q, qd, qdd, smoothing)


def link_bodies(model: RobotModel):
    """
    Return each link's (mass [kg], com [m], inertia about the com [kg m^2]), payload merged.

    :param model: the robot.
    :return: a list of N tuples, in the joint frames.
    """
    payload = model.payload
    bodies = []
    for index, joint in enumerate(model.joints):
        body = (joint.mass, joint.com, joint.inertia)
        if payload is not None and payload.joint == index:
            body = combine_bodies((body, (payload.mass, payload.com, payload.inertia)))
        bodies.append(body)
    return bodies


def model_to_parameter_vector(model: RobotModel) -> np.ndarray:
    """
    Return the parameter vector pi of a model: its links (payload merged) and its drives.

    ``torque_regressor(model, q, qd, qdd) @ model_to_parameter_vector(model)`` is
    ``inverse_dynamics(model, q, qd, qdd)`` (friction included) to rounding.

    :param model: the robot.
    :return: pi, shape (13 N,), in the order of :func:`parameter_names`.
    """
    n = model.dof
    pi = np.zeros(parameter_count(model))
    for j, (mass, com, inertia) in enumerate(link_bodies(model)):
        com = np.asarray(com, dtype=float)
        inertia = inertia + mass * (com @ com * np.eye(3) - np.outer(com, com))
        link = pi[LINK_PARAMETERS * j:LINK_PARAMETERS * (j + 1)]
        link[0] = mass
        link[1:4] = mass * com
        link[4:] = [inertia[entry] for entry in _INERTIA_ENTRIES]
    actuators = pi[LINK_PARAMETERS * n:].reshape(n, ACTUATOR_PARAMETERS)
    for row, joint in zip(actuators, model.joints):
        row[:] = joint.armature, joint.viscous_friction, joint.coulomb_friction
    return pi


def model_from_parameter_vector(model: RobotModel, pi) -> RobotModel:
    """
    Return the robot of ``model`` with the link and drive parameters of ``pi``.

    Link j gets mass m, centre of mass c = h / m and inertia about the CoM
    I - m (|c|^2 E - c c^T); m = 0 with h = 0 is a massless link (its inertia must then be 0).
    Joint i gets the armature, viscous and Coulomb friction of ``pi``. The kinematics, gravity,
    effort limits and smoothing velocities are those of ``model``; there is no payload (a
    payload of ``model`` is part of its link's parameters). The new model is validated by
    :func:`inverse_dynamics.mathematics.model.model_from_parameters`, like any other.

    :param model: the robot whose kinematics, gravity, effort limits and smoothing velocities
        to keep.
    :param pi: the parameter vector, shape (13 N,), in the order of :func:`parameter_names`.
    :return: a :class:`RobotModel` (source ``'parameter vector'``).
    :raises ConfigError: if ``pi`` is not physically consistent (m < 0, m = 0 with h != 0, the
        inertia about the CoM not positive semi-definite, a drive value < 0, a non-finite
        value), naming the joint and the parameter as the model's checks do.
    """
    count = parameter_count(model)
    pi = np.ascontiguousarray(pi, dtype=np.float64)
    if pi.shape != (count,):
        raise ValueError(f'pi: expected {count} values (see parameter_names), got shape '
                         f'{pi.shape}')
    n = model.dof
    parameters = {'joints': list(model.joint_names), 'gravity': model.gravity.tolist()}
    actuators = pi[LINK_PARAMETERS * n:].reshape(n, ACTUATOR_PARAMETERS)
    for j, joint in enumerate(model.joints):
        link = pi[LINK_PARAMETERS * j:LINK_PARAMETERS * (j + 1)]
        mass = float(link[0])
        first_moment = link[1:4]
        inertia = np.empty((3, 3))
        for value, (row, col) in zip(link[4:], _INERTIA_ENTRIES):
            inertia[row, col] = inertia[col, row] = value
        if mass == 0.0:
            # The model cannot say this: it has no first moment, only a CoM.
            if np.any(first_moment):
                raise ConfigError(
                    f'{PARAMETER_VECTOR_SOURCE}: {joint.name}.mcx, .mcy, .mcz: must be zero for '
                    f'a massless link (m = 0), got {first_moment.tolist()}')
            com = np.zeros(3)
        elif mass > 0.0:
            com = first_moment / mass
            inertia -= (first_moment @ first_moment * np.eye(3)
                        - np.outer(first_moment, first_moment)) / mass
        else:
            com = np.zeros(3)  # the model's check of the mass says what is wrong
        name = joint.name
        parameters.update({
            f'{name}.type': joint.joint_type,
            f'{name}.axis': joint.axis.tolist(),
            f'{name}.origin_xyz': joint.origin_xyz.tolist(),
            f'{name}.origin_rpy': joint.origin_rpy.tolist(),
            f'{name}.mass': mass,
            f'{name}.com': com.tolist(),
            f'{name}.armature': float(actuators[j, 0]),
            f'{name}.friction.viscous': float(actuators[j, 1]),
            f'{name}.friction.coulomb': float(actuators[j, 2]),
            f'{name}.friction.smoothing_velocity': joint.smoothing_velocity,
        })
        parameters.update({f'{name}.inertia.{key}': float(inertia[entry])
                           for entry, key in _MODEL_INERTIA_KEYS.items()})
        if math.isfinite(joint.effort_limit):
            parameters[f'{name}.effort_limit'] = joint.effort_limit
        if joint.collision_threshold:
            parameters[f'{name}.collision_threshold'] = joint.collision_threshold
    return model_from_parameters(parameters, source=PARAMETER_VECTOR_SOURCE)
