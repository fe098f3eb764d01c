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
link that joint j carries), in the frame of joint j: m mass [kg], c centre of mass [m],
h = m c first moment [kg m], I = I_c + m (|c|^2 E - c c^T) inertia about the joint-frame origin
[kg m^2] (parallel-axis theorem; I_c about the CoM as in the model, E the 3x3 identity).
Joint i's actuator: armature J_i [kg m^2 | kg], viscous friction F_v,i [N m s/rad | N s/m],
Coulomb friction F_c,i [N m | N] smoothed by tanh(qd_i / s_i), s_i the smoothing velocity
[rad/s | m/s].

Parameter vector (Pinocchio's ``Inertia.toDynamicParameters`` for each link, then the
actuators), joints numbered 0 .. N - 1 in model order::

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
the rotation and origin of frame k in frame k - 1). One forward pass computes w_j, dw_j, a_j
(as in :mod:`inverse_dynamics.dynamics`) and the blocks; there is no backward pass. Cost
O(N^2) per sample. The actuator columns of row i are qdd_i, qd_i and tanh(qd_i / s_i).

The kernels are compiled by numba (cached on disk after the first run); the public functions
check the array shapes, because the kernels trust them.
"""

import math
from typing import NamedTuple, Tuple
import weakref

from inverse_dynamics.model import ConfigError, model_from_parameters, RobotModel, rpy_to_matrix
from numba import njit
import numpy as np

LINK_PARAMETER_NAMES = ('m', 'mcx', 'mcy', 'mcz', 'ixx', 'ixy', 'iyy', 'ixz', 'iyz', 'izz')
ACTUATOR_PARAMETER_NAMES = ('armature', 'viscous', 'coulomb')
LINK_PARAMETERS = len(LINK_PARAMETER_NAMES)
ACTUATOR_PARAMETERS = len(ACTUATOR_PARAMETER_NAMES)
DEFAULT_SMOOTHING_VELOCITY = 0.01  # [rad/s | m/s]
# The source that model_from_parameter_vector's models and error messages name.
PARAMETER_VECTOR_SOURCE = 'parameter vector'
# pi_j[4:10] in Pinocchio's order, as (row, column) of the 3x3 inertia about the origin.
_INERTIA_ENTRIES = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))
_MODEL_INERTIA_KEYS = {(0, 0): 'ixx', (0, 1): 'ixy', (0, 2): 'ixz', (1, 1): 'iyy',
                       (1, 2): 'iyz', (2, 2): 'izz'}

_JIT = {'cache': True}


@njit(inline='always')
def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(inline='always')
def _rotate_back(rot, x, y, z):
    """Return rot.T @ v for a 3x3 array ``rot``."""
    return (rot[0, 0] * x + rot[1, 0] * y + rot[2, 0] * z,
            rot[0, 1] * x + rot[1, 1] * y + rot[2, 1] * z,
            rot[0, 2] * x + rot[1, 2] * y + rot[2, 2] * z)


@njit(**_JIT)
def _regressor(origin_rotation, origin_xyz, axis, prismatic, gravity, smoothing,
               q, qd, qdd, rot, motion, out):
    """
    Fill ``out`` (N x 13 N) with the regressor at one sample.

    rot (3x3) and motion (N x 6: joint i's unit motion u, t in the current link frame) are
    scratch arrays, passed in so that the batch loop allocates nothing.
    """
    n = q.shape[0]
    out[:, :] = 0.0
    wx = wy = wz = 0.0
    bx = by = bz = 0.0  # dw, the angular acceleration
    lx, ly, lz = -gravity[0], -gravity[1], -gravity[2]
    for j in range(n):
        zx, zy, zz = axis[j, 0], axis[j, 1], axis[j, 2]
        origin = origin_rotation[j]
        if prismatic[j]:
            rot[:, :] = origin
            px = origin_xyz[j, 0] + (origin[0, 0] * zx + origin[0, 1] * zy
                                     + origin[0, 2] * zz) * q[j]
            py = origin_xyz[j, 1] + (origin[1, 0] * zx + origin[1, 1] * zy
                                     + origin[1, 2] * zz) * q[j]
            pz = origin_xyz[j, 2] + (origin[2, 0] * zx + origin[2, 1] * zy
                                     + origin[2, 2] * zz) * q[j]
        else:
            c = math.cos(q[j])
            s = math.sin(q[j])
            v = 1.0 - c
            # Rodrigues: c E + s [z]x + (1 - c) z z^T
            e00, e01, e02 = c + v * zx * zx, v * zx * zy - s * zz, v * zx * zz + s * zy
            e10, e11, e12 = v * zy * zx + s * zz, c + v * zy * zy, v * zy * zz - s * zx
            e20, e21, e22 = v * zz * zx - s * zy, v * zz * zy + s * zx, c + v * zz * zz
            for r in range(3):
                a0, a1, a2 = origin[r, 0], origin[r, 1], origin[r, 2]
                rot[r, 0] = a0 * e00 + a1 * e10 + a2 * e20
                rot[r, 1] = a0 * e01 + a1 * e11 + a2 * e21
                rot[r, 2] = a0 * e02 + a1 * e12 + a2 * e22
            px, py, pz = origin_xyz[j, 0], origin_xyz[j, 1], origin_xyz[j, 2]

        # the link's kinematics, as in the RNEA's forward pass
        tx, ty, tz = _cross(bx, by, bz, px, py, pz)
        sx, sy, sz = _cross(wx, wy, wz, px, py, pz)
        sx, sy, sz = _cross(wx, wy, wz, sx, sy, sz)
        lx, ly, lz = _rotate_back(rot, lx + tx + sx, ly + ty + sy, lz + tz + sz)
        wx, wy, wz = _rotate_back(rot, wx, wy, wz)
        bx, by, bz = _rotate_back(rot, bx, by, bz)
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
            motion[i, 0], motion[i, 1], motion[i, 2] = _rotate_back(rot, ux, uy, uz)
            motion[i, 3], motion[i, 4], motion[i, 5] = _rotate_back(
                rot, motion[i, 3] + cx, motion[i, 4] + cy, motion[i, 5] + cz)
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
def _regressor_batch(origin_rotation, origin_xyz, axis, prismatic, gravity, smoothing,
                     q, qd, qdd, out):
    n = q.shape[1]
    rot = np.empty((3, 3))
    motion = np.empty((n, 6))
    for k in range(q.shape[0]):
        _regressor(origin_rotation, origin_xyz, axis, prismatic, gravity, smoothing,
                   q[k], qd[k], qdd[k], rot, motion, out[k])


# The kernels' view of a model, kept per model (RobotModel is immutable): building it takes
# about three times as long as a whole 6-joint regressor call.
_CHAINS = weakref.WeakKeyDictionary()


def _chain(model: RobotModel):
    chain = _CHAINS.get(model)
    if chain is None:
        chain = (np.array([rpy_to_matrix(joint.origin_rpy) for joint in model.joints]),
                 np.array([joint.origin_xyz for joint in model.joints]),
                 np.array([joint.axis for joint in model.joints]),
                 np.array([joint.is_prismatic for joint in model.joints]),
                 np.array(model.gravity, dtype=np.float64))
        _CHAINS[model] = chain
    return chain


def _vector(model: RobotModel, name: str, value) -> np.ndarray:
    array = np.ascontiguousarray(value, dtype=np.float64)
    if array.shape != (model.dof,):
        raise ValueError(f'{name}: expected {model.dof} values for joints '
                         f'{", ".join(model.joint_names)}, got shape {array.shape}')
    return array


def _samples(model: RobotModel, name: str, value) -> np.ndarray:
    array = np.ascontiguousarray(value, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != model.dof:
        raise ValueError(f'{name}: expected shape (samples, {model.dof}), got {array.shape}')
    return array


def _smoothing(model: RobotModel, smoothing_velocity) -> np.ndarray:
    if smoothing_velocity is None:
        return np.full(model.dof, DEFAULT_SMOOTHING_VELOCITY)
    smoothing = _vector(model, 'smoothing_velocity', smoothing_velocity)
    if not np.all(np.isfinite(smoothing) & (smoothing > 0.0)):
        raise ValueError(f'smoothing_velocity: must be finite and > 0 [rad/s | m/s], got '
                         f'{smoothing.tolist()}')
    return smoothing


def parameter_count(model: RobotModel) -> int:
    """
    Return P, the length of the parameter vector: 10 per link and 3 per actuator.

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
    Return the regressor Y(q, qd, qdd) with tau = Y pi (gravity included).

    :param model: the robot (its kinematics and gravity; its inertial values are not used).
    :param q: joint positions [rad | m], model joint order.
    :param qd: joint velocities [rad/s | m/s].
    :param qdd: joint accelerations [rad/s^2 | m/s^2].
    :param smoothing_velocity: per joint s_i [rad/s | m/s] of the Coulomb column
        tanh(qd_i / s_i); ``None`` for 0.01 each.
    :return: Y, shape (N, 13 N), columns as :func:`parameter_names` (row i in [N m | N] per
        unit of each parameter).
    """
    q, qd, qdd = (_vector(model, name, value)
                  for name, value in (('q', q), ('qd', qd), ('qdd', qdd)))
    smoothing = _smoothing(model, smoothing_velocity)
    out = np.empty((model.dof, parameter_count(model)))
    _regressor(*_chain(model), smoothing, q, qd, qdd, np.empty((3, 3)),
               np.empty((model.dof, 6)), out)
    return out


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
    :param smoothing_velocity: per joint s_i [rad/s | m/s]; ``None`` for 0.01 each.
    :return: Y, shape (samples, N, 13 N).
    """
    q, qd, qdd = (_samples(model, name, value)
                  for name, value in (('q', q), ('qd', qd), ('qdd', qdd)))
    if not q.shape == qd.shape == qdd.shape:
        raise ValueError(f'q, qd, qdd: shapes differ: {q.shape}, {qd.shape}, {qdd.shape}')
    smoothing = _smoothing(model, smoothing_velocity)
    out = np.empty((q.shape[0], model.dof, parameter_count(model)))
    _regressor_batch(*_chain(model), smoothing, q, qd, qdd, out)
    return out


def model_to_parameter_vector(model: RobotModel, armature=None, viscous=None,
                              coulomb=None) -> np.ndarray:
    """
    Return the parameter vector pi of a model's links and of the given actuator values.

    The model holds no actuator values yet, so they are arguments, zero when left out.

    :param model: the robot.
    :param armature: per joint J_i [kg m^2 | kg]; ``None`` for zeros.
    :param viscous: per joint viscous friction F_v,i [N m s/rad | N s/m]; ``None`` for zeros.
    :param coulomb: per joint Coulomb friction F_c,i [N m | N]; ``None`` for zeros.
    :return: pi, shape (13 N,), in the order of :func:`parameter_names`.
    """
    n = model.dof
    pi = np.zeros(parameter_count(model))
    for j, joint in enumerate(model.joints):
        com = joint.com
        inertia = joint.inertia + joint.mass * (com @ com * np.eye(3) - np.outer(com, com))
        link = pi[LINK_PARAMETERS * j:LINK_PARAMETERS * (j + 1)]
        link[0] = joint.mass
        link[1:4] = joint.mass * com
        link[4:] = [inertia[entry] for entry in _INERTIA_ENTRIES]
    actuators = pi[LINK_PARAMETERS * n:].reshape(n, ACTUATOR_PARAMETERS)
    for column, (name, value) in enumerate(
            (('armature', armature), ('viscous', viscous), ('coulomb', coulomb))):
        if value is not None:
            actuators[:, column] = _vector(model, name, value)
    return pi


class ActuatedModel(NamedTuple):
    """A robot model with the actuator values that :class:`RobotModel` does not hold (yet)."""

    model: RobotModel
    armature: np.ndarray  # per joint [kg m^2 | kg]
    viscous: np.ndarray   # per joint [N m s/rad | N s/m]
    coulomb: np.ndarray   # per joint [N m | N]


def model_from_parameter_vector(model: RobotModel, pi) -> ActuatedModel:
    """
    Return a model with the kinematics of ``model`` and the link parameters of ``pi``.

    Link j gets mass m, centre of mass c = h / m and inertia about the CoM
    I - m (|c|^2 E - c c^T); m = 0 with h = 0 is a massless link (its inertia must then be 0).
    The new model is validated by :func:`model_from_parameters`, like any other.

    :param model: the robot whose kinematics, gravity and effort limits to keep.
    :param pi: the parameter vector, shape (13 N,), in the order of :func:`parameter_names`.
    :return: an :class:`ActuatedModel`: the model (source ``'parameter vector'``) and the
        armature, viscous and Coulomb arrays of ``pi``.
    :raises ConfigError: if ``pi`` is not physically consistent (m < 0, m = 0 with h != 0, the
        inertia about the CoM not positive semi-definite, an actuator value < 0), naming
        the link or joint and the reason.
    """
    count = parameter_count(model)
    pi = np.ascontiguousarray(pi, dtype=np.float64)
    if pi.shape != (count,):
        raise ValueError(f'pi: expected {count} values (see parameter_names), got shape '
                         f'{pi.shape}')
    n = model.dof
    parameters = {'joints': list(model.joint_names), 'gravity': model.gravity.tolist()}
    for j, joint in enumerate(model.joints):
        link = pi[LINK_PARAMETERS * j:LINK_PARAMETERS * (j + 1)]
        mass = float(link[0])
        first_moment = link[1:4]
        inertia = np.empty((3, 3))
        for value, (row, col) in zip(link[4:], _INERTIA_ENTRIES):
            inertia[row, col] = inertia[col, row] = value
        if mass == 0.0:
            if np.any(first_moment):
                raise ConfigError(
                    f'{PARAMETER_VECTOR_SOURCE}: {joint.name}.mcx, .mcy, .mcz: must be zero for '
                    f'a massless link (m = 0), got {first_moment.tolist()}')
            com = np.zeros(3)
        else:
            com = first_moment / mass
            inertia -= (first_moment @ first_moment * np.eye(3)
                        - np.outer(first_moment, first_moment)) / mass
        parameters.update({
            f'{joint.name}.type': joint.joint_type,
            f'{joint.name}.axis': joint.axis.tolist(),
            f'{joint.name}.origin_xyz': joint.origin_xyz.tolist(),
            f'{joint.name}.origin_rpy': joint.origin_rpy.tolist(),
            f'{joint.name}.mass': mass,
            f'{joint.name}.com': com.tolist(),
        })
        parameters.update({f'{joint.name}.inertia.{key}': float(inertia[entry])
                           for entry, key in _MODEL_INERTIA_KEYS.items()})
        if math.isfinite(joint.effort_limit):
            parameters[f'{joint.name}.effort_limit'] = joint.effort_limit
    actuators = pi[LINK_PARAMETERS * n:].reshape(n, ACTUATOR_PARAMETERS)
    for (j, column), value in np.ndenumerate(actuators):
        if not (math.isfinite(value) and value >= 0.0):
            raise ConfigError(
                f'{PARAMETER_VECTOR_SOURCE}: {model.joint_names[j]}.'
                f'{ACTUATOR_PARAMETER_NAMES[column]}: must be finite and >= 0, '
                f'got {float(value)!r}')
    return ActuatedModel(model_from_parameters(parameters, source=PARAMETER_VECTOR_SOURCE),
                         armature=actuators[:, 0].copy(), viscous=actuators[:, 1].copy(),
                         coulomb=actuators[:, 2].copy())
