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
The compiled kernels of the rigid-body dynamics and the packed model they read.

Legend and algorithms: :mod:`inverse_dynamics.mathematics.dynamics`, whose functions are the
way in (they check what these kernels trust) and which registers these kernels with their
argument types (:mod:`inverse_dynamics.mathematics.compilation`). The packed-column constants
and every kernel that reads them live in this one file, because numba's disk cache keys on the
file that defines a kernel. Imports numpy, numba and the model only.
"""

import math

from inverse_dynamics.mathematics.model import combine_bodies, RobotModel, rpy_to_matrix
from numba import njit
import numpy as np

# The GIL is kept: these kernels take microseconds, and releasing it on entry handed it to the
# middleware's threads in the middle of the node's callback (end to end at 1 kHz, median latency
# 1.15-1.26x a null relay's with nogil, 1.06-1.07x without).
_JIT = {'cache': True}

# The packed rows: one float64 row per joint, the only form in which the kernels see a model.
# These names are the only way into a row. They live in this file because numba's disk cache
# keys on the file that defines a kernel: moving a column recompiles every kernel instead of
# loading code compiled for the old layout.
_ROTATION = 0      # 9 entries: origin rotation (joint frame in the parent at q = 0), row-major
_TRANSLATION = 9   # 3: origin translation [m]
_AXIS = 12         # 3: unit joint axis in the joint frame
_PRISMATIC = 15    # 1.0 for a prismatic joint, 0.0 for a revolute one
_MASS = 16         # link mass [kg]
_COM = 17          # 3: link centre of mass in the joint frame [m]
_INERTIA = 20      # 9: link inertia about the CoM in the joint frame, row-major [kg m^2]
_ARMATURE = 29     # reflected rotor inertia [kg m^2 | kg]
_VISCOUS = 30      # viscous friction [N m s/rad | N s/m]
_COULOMB = 31      # Coulomb friction [N m | N]
_SMOOTHING = 32    # velocity scale of the Coulomb tanh [rad/s | m/s]
_WIDTH = 33


def _pack(model: RobotModel) -> np.ndarray:
    """Return the read-only packed rows of ``model`` (see the layout above), payload merged."""
    rows = np.zeros((model.dof, _WIDTH))
    payload = model.payload
    for index, (row, joint) in enumerate(zip(rows, model.joints)):
        mass, com, inertia = joint.mass, joint.com, joint.inertia
        if payload is not None and payload.joint == index:
            mass, com, inertia = combine_bodies(
                ((mass, com, inertia), (payload.mass, payload.com, payload.inertia)))
        row[_ROTATION:_ROTATION + 9] = rpy_to_matrix(joint.origin_rpy).ravel()
        row[_TRANSLATION:_TRANSLATION + 3] = joint.origin_xyz
        row[_AXIS:_AXIS + 3] = joint.axis
        row[_PRISMATIC] = 1.0 if joint.is_prismatic else 0.0
        row[_MASS] = mass
        row[_COM:_COM + 3] = com
        row[_INERTIA:_INERTIA + 9] = np.asarray(inertia).ravel()
        row[_ARMATURE] = joint.armature
        row[_VISCOUS] = joint.viscous_friction
        row[_COULOMB] = joint.coulomb_friction
        row[_SMOOTHING] = joint.smoothing_velocity
    rows.flags.writeable = False
    return rows


@njit(inline='always')
def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(inline='always')
def _rotate(rot, x, y, z):
    """Return rot @ v for a 3x3 array ``rot``."""
    return (rot[0, 0] * x + rot[0, 1] * y + rot[0, 2] * z,
            rot[1, 0] * x + rot[1, 1] * y + rot[1, 2] * z,
            rot[2, 0] * x + rot[2, 1] * y + rot[2, 2] * z)


@njit(inline='always')
def _rotate_back(rot, x, y, z):
    """Return rot.T @ v for a 3x3 array ``rot``."""
    return (rot[0, 0] * x + rot[1, 0] * y + rot[2, 0] * z,
            rot[0, 1] * x + rot[1, 1] * y + rot[2, 1] * z,
            rot[0, 2] * x + rot[1, 2] * y + rot[2, 2] * z)


@njit(inline='always')
def _inertia_times(row, x, y, z):
    """Return inertia @ v for the link inertia (about the CoM) of a packed row."""
    return (row[_INERTIA] * x + row[_INERTIA + 1] * y + row[_INERTIA + 2] * z,
            row[_INERTIA + 3] * x + row[_INERTIA + 4] * y + row[_INERTIA + 5] * z,
            row[_INERTIA + 6] * x + row[_INERTIA + 7] * y + row[_INERTIA + 8] * z)


@njit(**_JIT)
def _frames(packed, q, rot, pos):
    """Fill rot[i] (joint i to its parent) and pos[i] (origin of i in the parent) at q."""
    for i in range(q.shape[0]):
        row = packed[i]
        zx, zy, zz = row[_AXIS], row[_AXIS + 1], row[_AXIS + 2]
        if row[_PRISMATIC] > 0.5:
            for r in range(3):
                a0 = row[_ROTATION + 3 * r]
                a1 = row[_ROTATION + 3 * r + 1]
                a2 = row[_ROTATION + 3 * r + 2]
                rot[i, r, 0] = a0
                rot[i, r, 1] = a1
                rot[i, r, 2] = a2
                pos[i, r] = row[_TRANSLATION + r] + (a0 * zx + a1 * zy + a2 * zz) * q[i]
        else:
            c = math.cos(q[i])
            s = math.sin(q[i])
            v = 1.0 - c
            # Rodrigues: c I + s [z]x + (1 - c) z z^T
            e00, e01, e02 = c + v * zx * zx, v * zx * zy - s * zz, v * zx * zz + s * zy
            e10, e11, e12 = v * zy * zx + s * zz, c + v * zy * zy, v * zy * zz - s * zx
            e20, e21, e22 = v * zz * zx - s * zy, v * zz * zy + s * zx, c + v * zz * zz
            for r in range(3):
                a0 = row[_ROTATION + 3 * r]
                a1 = row[_ROTATION + 3 * r + 1]
                a2 = row[_ROTATION + 3 * r + 2]
                rot[i, r, 0] = a0 * e00 + a1 * e10 + a2 * e20
                rot[i, r, 1] = a0 * e01 + a1 * e11 + a2 * e21
                rot[i, r, 2] = a0 * e02 + a1 * e12 + a2 * e22
                pos[i, r] = row[_TRANSLATION + r]


# Kernels that call kernels inline them (inline='always'): a compiled call that is not inlined
# passes every array with reference counting, some 20 ns per array and call, which on a 1 us
# RNEA is measurable.
@njit(inline='always')
def _rnea_inline(packed, gravity, q, qd, qdd, friction_qd, tau):
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    _frames(packed, q, rot, pos)
    _rnea_at(packed, gravity, rot, pos, qd, qdd, friction_qd, tau)


@njit(**_JIT)
def _rnea(packed, gravity, q, qd, qdd, friction_qd, tau):
    """Write into tau the RNEA (armature included) plus the friction at friction_qd."""
    _rnea_inline(packed, gravity, q, qd, qdd, friction_qd, tau)


@njit(inline='always')
def _rnea_at(packed, gravity, rot, pos, qd, qdd, friction_qd, tau):
    """
    Write into tau the RNEA with the frames at q given (rot, pos from _frames).

    The drives are part of it: the armature times qdd and the friction at friction_qd (zeros
    leave it out exactly), added where each joint's effort is written.
    """
    n = qd.shape[0]
    force = np.empty((n, 3))
    torque = np.empty((n, 3))
    wx = wy = wz = 0.0
    ax = ay = az = 0.0
    lx, ly, lz = -gravity[0], -gravity[1], -gravity[2]
    for i in range(n):
        row = packed[i]
        px, py, pz = pos[i, 0], pos[i, 1], pos[i, 2]
        # linear acceleration of the new origin, still in the parent frame
        tx, ty, tz = _cross(ax, ay, az, px, py, pz)
        sx, sy, sz = _cross(wx, wy, wz, px, py, pz)
        sx, sy, sz = _cross(wx, wy, wz, sx, sy, sz)
        lx, ly, lz = _rotate_back(rot[i], lx + tx + sx, ly + ty + sy, lz + tz + sz)
        wx, wy, wz = _rotate_back(rot[i], wx, wy, wz)
        ax, ay, az = _rotate_back(rot[i], ax, ay, az)
        zx, zy, zz = row[_AXIS], row[_AXIS + 1], row[_AXIS + 2]
        if row[_PRISMATIC] > 0.5:
            cx, cy, cz = _cross(wx, wy, wz, zx, zy, zz)
            lx += zx * qdd[i] + 2.0 * cx * qd[i]
            ly += zy * qdd[i] + 2.0 * cy * qd[i]
            lz += zz * qdd[i] + 2.0 * cz * qd[i]
        else:
            cx, cy, cz = _cross(wx, wy, wz, zx, zy, zz)
            ax += zx * qdd[i] + cx * qd[i]
            ay += zy * qdd[i] + cy * qd[i]
            az += zz * qdd[i] + cz * qd[i]
            wx += zx * qd[i]
            wy += zy * qd[i]
            wz += zz * qd[i]
        mass = row[_MASS]
        cx, cy, cz = row[_COM], row[_COM + 1], row[_COM + 2]
        tx, ty, tz = _cross(ax, ay, az, cx, cy, cz)
        sx, sy, sz = _cross(wx, wy, wz, cx, cy, cz)
        sx, sy, sz = _cross(wx, wy, wz, sx, sy, sz)
        force[i, 0] = mass * (lx + tx + sx)
        force[i, 1] = mass * (ly + ty + sy)
        force[i, 2] = mass * (lz + tz + sz)
        hx, hy, hz = _inertia_times(row, wx, wy, wz)
        sx, sy, sz = _cross(wx, wy, wz, hx, hy, hz)
        tx, ty, tz = _inertia_times(row, ax, ay, az)
        torque[i, 0] = tx + sx
        torque[i, 1] = ty + sy
        torque[i, 2] = tz + sz
    fx = fy = fz = 0.0
    nx = ny = nz = 0.0
    for i in range(n - 1, -1, -1):
        row = packed[i]
        if i + 1 < n:
            fx, fy, fz = _rotate(rot[i + 1], fx, fy, fz)
            nx, ny, nz = _rotate(rot[i + 1], nx, ny, nz)
            sx, sy, sz = _cross(pos[i + 1, 0], pos[i + 1, 1], pos[i + 1, 2], fx, fy, fz)
            nx += sx
            ny += sy
            nz += sz
        tx, ty, tz = _cross(row[_COM], row[_COM + 1], row[_COM + 2],
                            force[i, 0], force[i, 1], force[i, 2])
        nx += torque[i, 0] + tx
        ny += torque[i, 1] + ty
        nz += torque[i, 2] + tz
        fx += force[i, 0]
        fy += force[i, 1]
        fz += force[i, 2]
        if row[_PRISMATIC] > 0.5:
            tau[i] = row[_AXIS] * fx + row[_AXIS + 1] * fy + row[_AXIS + 2] * fz
        else:
            tau[i] = row[_AXIS] * nx + row[_AXIS + 1] * ny + row[_AXIS + 2] * nz
        velocity = friction_qd[i]
        tau[i] += row[_ARMATURE] * qdd[i] + row[_VISCOUS] * velocity
        if row[_COULOMB] != 0.0:
            tau[i] += row[_COULOMB] * math.tanh(velocity / row[_SMOOTHING])


@njit(**_JIT)
def _add_friction(packed, qd, tau):
    """Add the drives' friction viscous qd + coulomb tanh(qd / s) to tau."""
    for i in range(tau.shape[0]):
        row = packed[i]
        velocity = qd[i]
        tau[i] += row[_VISCOUS] * velocity
        if row[_COULOMB] != 0.0:
            tau[i] += row[_COULOMB] * math.tanh(velocity / row[_SMOOTHING])


@njit(**_JIT)
def _rnea_friction(packed, gravity, q, qd, qdd, tau):
    """_rnea with the friction at qd: one argument less to unbox per call (tens of ns each)."""
    _rnea_inline(packed, gravity, q, qd, qdd, qd, tau)


@njit(inline='always')
def _mass_product(packed, rot, pos, accel, direction, value, tangent):
    """
    Write M(q) accel into value and its derivative along direction (in q) into tangent.

    rot and pos are the frames at q (from _frames). This is the RNEA with qd = 0 and g = 0,
    each quantity carried with its tangent (forward-mode differentiation).
    """
    n = accel.shape[0]
    force = np.empty((n, 6))
    torque = np.empty((n, 6))
    ax = ay = az = dax = day = daz = 0.0
    lx = ly = lz = dlx = dly = dlz = 0.0
    for i in range(n):
        row = packed[i]
        rot_i = rot[i]
        zx, zy, zz = row[_AXIS], row[_AXIS + 1], row[_AXIS + 2]
        prismatic = row[_PRISMATIC] > 0.5
        px, py, pz = pos[i, 0], pos[i, 1], pos[i, 2]
        if prismatic:
            dpx, dpy, dpz = _rotate(rot_i, zx * direction[i], zy * direction[i],
                                    zz * direction[i])
        else:
            dpx = dpy = dpz = 0.0
        tx, ty, tz = _cross(ax, ay, az, px, py, pz)
        ux, uy, uz = lx + tx, ly + ty, lz + tz
        tx, ty, tz = _cross(dax, day, daz, px, py, pz)
        sx, sy, sz = _cross(ax, ay, az, dpx, dpy, dpz)
        dux, duy, duz = dlx + tx + sx, dly + ty + sy, dlz + tz + sz
        lx, ly, lz = _rotate_back(rot_i, ux, uy, uz)
        dlx, dly, dlz = _rotate_back(rot_i, dux, duy, duz)
        ax, ay, az = _rotate_back(rot_i, ax, ay, az)
        dax, day, daz = _rotate_back(rot_i, dax, day, daz)
        if prismatic:
            lx += zx * accel[i]
            ly += zy * accel[i]
            lz += zz * accel[i]
        else:
            # d(R^T x) = -delta z x (R^T x) for R = R0 Rot(z, q)
            tx, ty, tz = _cross(zx, zy, zz, lx, ly, lz)
            dlx -= direction[i] * tx
            dly -= direction[i] * ty
            dlz -= direction[i] * tz
            tx, ty, tz = _cross(zx, zy, zz, ax, ay, az)
            dax -= direction[i] * tx
            day -= direction[i] * ty
            daz -= direction[i] * tz
            ax += zx * accel[i]
            ay += zy * accel[i]
            az += zz * accel[i]
        mass = row[_MASS]
        cx, cy, cz = row[_COM], row[_COM + 1], row[_COM + 2]
        tx, ty, tz = _cross(ax, ay, az, cx, cy, cz)
        force[i, 0] = mass * (lx + tx)
        force[i, 1] = mass * (ly + ty)
        force[i, 2] = mass * (lz + tz)
        tx, ty, tz = _cross(dax, day, daz, cx, cy, cz)
        force[i, 3] = mass * (dlx + tx)
        force[i, 4] = mass * (dly + ty)
        force[i, 5] = mass * (dlz + tz)
        torque[i, 0], torque[i, 1], torque[i, 2] = _inertia_times(row, ax, ay, az)
        torque[i, 3], torque[i, 4], torque[i, 5] = _inertia_times(row, dax, day, daz)
    fx = fy = fz = dfx = dfy = dfz = 0.0
    nx = ny = nz = dnx = dny = dnz = 0.0
    for i in range(n - 1, -1, -1):
        row = packed[i]
        if i + 1 < n:
            child = packed[i + 1]
            rot_c = rot[i + 1]
            zx, zy, zz = child[_AXIS], child[_AXIS + 1], child[_AXIS + 2]
            if child[_PRISMATIC] > 0.5:
                dpx, dpy, dpz = _rotate(rot_c, zx * direction[i + 1], zy * direction[i + 1],
                                        zz * direction[i + 1])
            else:
                # d(R y) = R (delta z x y)
                dpx = dpy = dpz = 0.0
                tx, ty, tz = _cross(zx, zy, zz, fx, fy, fz)
                dfx += direction[i + 1] * tx
                dfy += direction[i + 1] * ty
                dfz += direction[i + 1] * tz
                tx, ty, tz = _cross(zx, zy, zz, nx, ny, nz)
                dnx += direction[i + 1] * tx
                dny += direction[i + 1] * ty
                dnz += direction[i + 1] * tz
            fx, fy, fz = _rotate(rot_c, fx, fy, fz)
            dfx, dfy, dfz = _rotate(rot_c, dfx, dfy, dfz)
            nx, ny, nz = _rotate(rot_c, nx, ny, nz)
            dnx, dny, dnz = _rotate(rot_c, dnx, dny, dnz)
            px, py, pz = pos[i + 1, 0], pos[i + 1, 1], pos[i + 1, 2]
            tx, ty, tz = _cross(px, py, pz, fx, fy, fz)
            nx += tx
            ny += ty
            nz += tz
            tx, ty, tz = _cross(dpx, dpy, dpz, fx, fy, fz)
            sx, sy, sz = _cross(px, py, pz, dfx, dfy, dfz)
            dnx += tx + sx
            dny += ty + sy
            dnz += tz + sz
        cx, cy, cz = row[_COM], row[_COM + 1], row[_COM + 2]
        tx, ty, tz = _cross(cx, cy, cz, force[i, 0], force[i, 1], force[i, 2])
        nx += torque[i, 0] + tx
        ny += torque[i, 1] + ty
        nz += torque[i, 2] + tz
        tx, ty, tz = _cross(cx, cy, cz, force[i, 3], force[i, 4], force[i, 5])
        dnx += torque[i, 3] + tx
        dny += torque[i, 4] + ty
        dnz += torque[i, 5] + tz
        fx += force[i, 0]
        fy += force[i, 1]
        fz += force[i, 2]
        dfx += force[i, 3]
        dfy += force[i, 4]
        dfz += force[i, 5]
        if row[_PRISMATIC] > 0.5:
            value[i] = row[_AXIS] * fx + row[_AXIS + 1] * fy + row[_AXIS + 2] * fz
            tangent[i] = row[_AXIS] * dfx + row[_AXIS + 1] * dfy + row[_AXIS + 2] * dfz
        else:
            value[i] = row[_AXIS] * nx + row[_AXIS + 1] * ny + row[_AXIS + 2] * nz
            tangent[i] = row[_AXIS] * dnx + row[_AXIS + 1] * dny + row[_AXIS + 2] * dnz
        value[i] += row[_ARMATURE] * accel[i]  # a constant: no tangent


@njit(**_JIT)
def _symmetrize(matrix):
    """Average M with its transpose: the columns agree to rounding, M is exactly symmetric."""
    n = matrix.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            mean = 0.5 * (matrix[i, j] + matrix[j, i])
            matrix[i, j] = mean
            matrix[j, i] = mean


@njit(**_JIT)
def _mass_matrix(packed, q, mass):
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    _frames(packed, q, rot, pos)
    unit = np.zeros(n)
    direction = np.zeros(n)
    scratch = np.empty(n)
    for k in range(n):
        unit[k] = 1.0
        _mass_product(packed, rot, pos, unit, direction, mass[:, k], scratch)
        unit[k] = 0.0
    _symmetrize(mass)


@njit(**_JIT)
def _mass_and_coriolis(packed, q, qd, mass, coriolis):
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    _frames(packed, q, rot, pos)
    mass_dot = np.empty((n, n))
    momentum_jacobian = np.empty((n, n))
    unit = np.zeros(n)
    scratch = np.empty(n)
    for k in range(n):
        unit[k] = 1.0
        for product in range(2):  # one call site: _mass_product is inlined once
            if product == 0:
                # column k of M and of dM/dt = directional derivative of M e_k along qd
                accel, direction, value, tangent = unit, qd, mass[:, k], mass_dot[:, k]
            else:
                # column k of A = derivative of M qd along e_k
                accel, direction, value, tangent = qd, unit, scratch, momentum_jacobian[:, k]
            _mass_product(packed, rot, pos, accel, direction, value, tangent)
        unit[k] = 0.0
    _symmetrize(mass)
    for i in range(n):
        for j in range(n):
            coriolis[i, j] = 0.5 * (
                mass_dot[i, j] + momentum_jacobian[i, j] - momentum_jacobian[j, i])


@njit(**_JIT)
def _rnea_at_frames(packed, gravity, rot, pos, qd, qdd, friction_qd, tau):
    """_rnea_at as a call of its own: inlining it thrice would double _terms_batch's compile."""
    _rnea_at(packed, gravity, rot, pos, qd, qdd, friction_qd, tau)


@njit(cache=True, nogil=True)
def _terms_batch(packed, gravity, q, qd, qdd, inertial, coriolis, weight, friction):
    """Write the four terms of tau per sample: M qdd, C qd, g, tau_f (frames computed once)."""
    n = q.shape[1]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    zero = np.zeros(n)
    zero_gravity = np.zeros(3)
    for k in range(q.shape[0]):
        _frames(packed, q[k], rot, pos)
        _rnea_at_frames(packed, zero_gravity, rot, pos, zero, qdd[k], zero, inertial[k])
        _rnea_at_frames(packed, zero_gravity, rot, pos, qd[k], zero, zero, coriolis[k])
        _rnea_at_frames(packed, gravity, rot, pos, zero, zero, zero, weight[k])
        friction[k, :] = 0.0
        _add_friction(packed, qd[k], friction[k])


@njit(cache=True, nogil=True)  # long-running: other Python threads may go on meanwhile
def _rnea_batch(packed, gravity, q, qd, qdd, friction_qd, tau):
    for k in range(q.shape[0]):
        _rnea_inline(packed, gravity, q[k], qd[k], qdd[k], friction_qd[k], tau[k])


@njit(**_JIT)
def gather_finite(source, index, out):
    """
    Write ``source[index]`` into ``out``; return whether every value written is finite.

    A hot-path kernel (the node's): it trusts its arguments, so check them first.

    :param source: float64 values of an ``array.array('d')`` (a message field).
    :param index: int array, ``out.shape[0]`` positions into ``source``, all in range.
    :param out: float64 array to fill.
    :return: true if no value is NaN or infinite.
    """
    finite = True
    for k in range(index.shape[0]):
        value = source[index[k]]
        out[k] = value
        if not math.isfinite(value):
            finite = False
    return finite


@njit(inline='always')
def _frame_jacobian_inline(packed, q, joint, placement, in_frame_axes, jacobian):
    """
    Write into jacobian (6 x n) the geometric Jacobian of a frame fixed to joint's link.

    ``placement`` (4 x 3) is the frame in that joint's frame: rows 0-2 its rotation (frame to
    joint axes), row 3 its origin [m] (joint -1: the base, whose Jacobian is zero). Rows 0-2 of
    J are the linear velocity of the frame's origin, rows 3-5 the angular velocity of the link,
    per unit joint velocity; in base axes, or in the frame's own axes.
    """
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    _frames(packed, q, rot, pos)
    rotations = np.empty((n, 3, 3))  # joint frames in the base
    origins = np.empty((n, 3))
    # Element by element: np.eye and an array assignment (rotations[i] = ...) cost seconds of
    # compile time each (about 9 s of this kernel's 10 s), loops nothing.
    current = np.zeros((3, 3))
    for r in range(3):
        current[r, r] = 1.0
    px = py = pz = 0.0
    for i in range(joint + 1):
        dx, dy, dz = _rotate(current, pos[i, 0], pos[i, 1], pos[i, 2])
        px, py, pz = px + dx, py + dy, pz + dz
        following = rotations[i]
        for r in range(3):
            for c in range(3):
                following[r, c] = (current[r, 0] * rot[i, 0, c] + current[r, 1] * rot[i, 1, c]
                                   + current[r, 2] * rot[i, 2, c])
        current = following
        origins[i, 0], origins[i, 1], origins[i, 2] = px, py, pz
    # The frame: its origin in the base, its axes (frame to base)
    dx, dy, dz = _rotate(current, placement[3, 0], placement[3, 1], placement[3, 2])
    px, py, pz = px + dx, py + dy, pz + dz
    axes = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            axes[r, c] = (current[r, 0] * placement[0, c] + current[r, 1] * placement[1, c]
                          + current[r, 2] * placement[2, c])
    for j in range(n):
        if j > joint:
            for k in range(6):
                jacobian[k, j] = 0.0
            continue
        row = packed[j]
        zx, zy, zz = _rotate(rotations[j], row[_AXIS], row[_AXIS + 1], row[_AXIS + 2])
        if row[_PRISMATIC] > 0.5:
            lx, ly, lz, ax, ay, az = zx, zy, zz, 0.0, 0.0, 0.0
        else:
            lx, ly, lz = _cross(zx, zy, zz, px - origins[j, 0], py - origins[j, 1],
                                pz - origins[j, 2])
            ax, ay, az = zx, zy, zz
        if in_frame_axes:
            lx, ly, lz = _rotate_back(axes, lx, ly, lz)
            ax, ay, az = _rotate_back(axes, ax, ay, az)
        jacobian[0, j], jacobian[1, j], jacobian[2, j] = lx, ly, lz
        jacobian[3, j], jacobian[4, j], jacobian[5, j] = ax, ay, az


@njit(**_JIT)
def _frame_jacobian(packed, q, joint, placement, in_frame_axes, jacobian):
    """Write the 6 x n Jacobian of a frame fixed to joint's link (see _frame_jacobian_inline)."""
    _frame_jacobian_inline(packed, q, joint, placement, in_frame_axes, jacobian)


@njit(**_JIT)
def _tip_jacobian(packed, q, in_tip_axes, jacobian):
    """
    Write into jacobian (6 x n) the geometric Jacobian of the last joint frame's origin.

    Rows 0-2 are the linear velocity of that origin, rows 3-5 the angular velocity of the last
    link, per unit joint velocity; in base axes, or in the last joint frame's axes.
    """
    placement = np.zeros((4, 3))
    for i in range(3):
        placement[i, i] = 1.0
    _frame_jacobian_inline(packed, q, q.shape[0] - 1, placement, in_tip_axes, jacobian)


@njit(**_JIT)
def _add_wrench(packed, q, wrench, in_tip_axes, tau):
    """Add J^T wrench to tau: what the joints supply for the tip to exert the wrench."""
    n = q.shape[0]
    jacobian = np.empty((6, n))
    _tip_jacobian(packed, q, in_tip_axes, jacobian)
    for j in range(n):
        total = 0.0
        for k in range(6):
            total += jacobian[k, j] * wrench[k]
        tau[j] += total


@njit(inline='always')
def _solve_positive_definite(matrix, vector):
    """
    Solve matrix x = vector for a symmetric positive definite matrix, by Cholesky, in place.

    ``vector`` becomes x and the lower triangle of ``matrix`` its factor L (L L^T = matrix).
    Return false, leaving both half-written, if the matrix is not positive definite.
    """
    m = vector.shape[0]
    for j in range(m):
        total = matrix[j, j]
        for k in range(j):
            total -= matrix[j, k] * matrix[j, k]
        if not total > 0.0:
            return False
        diagonal = math.sqrt(total)
        matrix[j, j] = diagonal
        for i in range(j + 1, m):
            total = matrix[i, j]
            for k in range(j):
                total -= matrix[i, k] * matrix[j, k]
            matrix[i, j] = total / diagonal
    for i in range(m):  # L y = vector
        total = vector[i]
        for k in range(i):
            total -= matrix[i, k] * vector[k]
        vector[i] = total / matrix[i, i]
    for i in range(m - 1, -1, -1):  # L^T x = y
        total = vector[i]
        for k in range(i + 1, m):
            total -= matrix[k, i] * vector[k]
        vector[i] = total / matrix[i, i]
    return True


@njit(**_JIT)
def _frame_wrench(packed, q, joint, placement, in_frame_axes, torques, damping, wrench):
    """
    Write into wrench the damped least-squares w with J^T w = torques, J the frame's Jacobian.

    w = (J J^T + damping^2 E)^-1 J torques, computed as J (J^T J + damping^2 E)^-1 torques when
    the chain has at most six joints (the smaller system; the two are equal). Return false if
    the system is not positive definite (damping 0 at a singular configuration) or the wrench
    not finite (overflow).
    """
    n = q.shape[0]
    jacobian = np.empty((6, n))
    _frame_jacobian_inline(packed, q, joint, placement, in_frame_axes, jacobian)
    squared = damping * damping
    if n <= 6:
        gram = np.empty((n, n))
        for i in range(n):
            for j in range(n):
                total = 0.0
                for k in range(6):
                    total += jacobian[k, i] * jacobian[k, j]
                gram[i, j] = total
            gram[i, i] += squared
        solution = torques.copy()
        if not _solve_positive_definite(gram, solution):
            return False
        finite = True
        for k in range(6):
            total = 0.0
            for j in range(n):
                total += jacobian[k, j] * solution[j]
            wrench[k] = total
            finite = finite and math.isfinite(total)
        return finite
    gram = np.empty((6, 6))
    for i in range(6):
        for j in range(6):
            total = 0.0
            for k in range(n):
                total += jacobian[i, k] * jacobian[j, k]
            gram[i, j] = total
        gram[i, i] += squared
    solution = np.empty(6)
    for i in range(6):
        total = 0.0
        for k in range(n):
            total += jacobian[i, k] * torques[k]
        solution[i] = total
    if not _solve_positive_definite(gram, solution):
        return False
    finite = True
    for k in range(6):
        wrench[k] = solution[k]
        finite = finite and math.isfinite(solution[k])
    return finite


@njit(**_JIT)
def _observer_step(packed, gravity, q, qd, effort, gain, dt, state, torques):
    """
    Advance the momentum observer by one sample; return whether every new value is finite.

    state[0] holds the last sample's momentum p = M(q) qd, state[1] its integrand
    beta = effort + dM/dt qd - (C qd + g + tau_f), which is tau + C^T qd - g with the friction
    taken off the effort (C^T qd = dM/dt qd - C qd). torques holds r. With dt > 0,
    r += (1 - exp(-gain dt)) (w - r), w = (p - p_last) / dt - (beta + beta_last) / 2 the
    external effort over the step; with dt <= 0 the observer starts at this sample (r = 0). Both
    products come from one pass each: p and dM/dt qd from the forward-mode mass product, C qd +
    g + tau_f from the RNEA at qdd = 0. Nothing is written unless all of it is finite.
    """
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    _frames(packed, q, rot, pos)
    momentum = np.empty(n)
    momentum_dot = np.empty(n)
    beta = np.empty(n)
    _mass_product(packed, rot, pos, qd, qd, momentum, momentum_dot)
    zero = np.zeros(n)
    _rnea_at(packed, gravity, rot, pos, qd, zero, qd, beta)
    estimate = np.zeros(n)
    for i in range(n):
        beta[i] = effort[i] + momentum_dot[i] - beta[i]
        if dt > 0.0:
            measured = (momentum[i] - state[0, i]) / dt - 0.5 * (beta[i] + state[1, i])
            estimate[i] = torques[i] - math.expm1(-gain[i] * dt) * (measured - torques[i])
        if not (math.isfinite(momentum[i]) and math.isfinite(beta[i])
                and math.isfinite(estimate[i])):
            return False
    for i in range(n):
        state[0, i] = momentum[i]
        state[1, i] = beta[i]
        torques[i] = estimate[i]
    return True


@njit(inline='always')
def _clip(tau, limits, saturated):
    """Clip tau to +-limits, flag the clipped joints; return their count, -1 if not finite."""
    for i in range(tau.shape[0]):
        if not math.isfinite(tau[i]):
            return -1
    clipped = 0
    for i in range(tau.shape[0]):
        limit = limits[i]
        if tau[i] > limit:
            tau[i] = limit
        elif tau[i] < -limit:
            tau[i] = -limit
        else:
            saturated[i] = False
            continue
        saturated[i] = True
        clipped += 1
    return clipped


@njit(**_JIT)
def _saturated_rnea(packed, gravity, q, qd, qdd, friction_qd, limits, tau, saturated):
    """Write tau clipped to +-limits into tau; return the clipped count, -1 if not finite."""
    _rnea_inline(packed, gravity, q, qd, qdd, friction_qd, tau)
    return _clip(tau, limits, saturated)


@njit(**_JIT)
def _saturated_rnea_wrench(packed, gravity, q, qd, qdd, friction_qd, wrench, in_tip_axes,
                           limits, tau, saturated):
    """As _saturated_rnea, with J^T wrench added before the clipping."""
    _rnea(packed, gravity, q, qd, qdd, friction_qd, tau)
    _add_wrench(packed, q, wrench, in_tip_axes, tau)
    return _clip(tau, limits, saturated)


@njit(cache=True, nogil=True)
def _saturated_batch(packed, gravity, q, qd, qdd, friction_qd, limits, tau, saturated):
    """Saturated tau of many samples; return the clipped count, -1 if any is not finite."""
    clipped = 0
    for k in range(q.shape[0]):
        count = _saturated_rnea(packed, gravity, q[k], qd[k], qdd[k], friction_qd[k], limits,
                                tau[k], saturated[k])
        if count < 0:
            return -1
        clipped += count
    return clipped
