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
Rigid-body dynamics of a serial chain: tau = M(q) qdd + C(q, qd) qd + g(q).

Legend (SI units): q joint positions [rad | m], qd velocities [rad/s | m/s], qdd accelerations
[rad/s^2 | m/s^2], tau efforts [N m | N]; M the joint-space inertia matrix, C the Coriolis
matrix built from the Christoffel symbols of M, g the generalized gravity vector.

Algorithms:

- ``inverse_dynamics``: the recursive Newton-Euler algorithm (RNEA) in link frames, O(N)
  (Featherstone 2008, ch. 5; Spong, Hutchinson, Vidyasagar 2006, sec. 7.5). Gravity enters as
  a base acceleration of -g.
- ``mass_matrix``: column k is the RNEA with qd = 0, g = 0 and qdd = e_k.
- ``coriolis_matrix``: C = (dM/dt + A - A^T) / 2 with A = d(M(q) qd)/dq (qd held fixed), which
  is the Christoffel-symbol matrix C_ij = sum_k (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k / 2.
  dM/dt and A are exact directional derivatives of M(q) w, computed by forward-mode
  differentiation (dual numbers, written out by hand) of the zero-velocity RNEA. This C makes
  dM/dt - 2C skew-symmetric and equals Pinocchio's ``computeCoriolisMatrix``.

The kernels (:mod:`inverse_dynamics.mathematics.kernels`) are compiled by numba (cached on disk
after the first run): interpreted Python costs some hundred microseconds per RNEA, far from the 1
kHz budget. The public functions check array shapes, because the compiled kernels trust them.
"""

import weakref

from inverse_dynamics.mathematics.compilation import (
    argument_type, MESSAGE_BUFFER, register_kernels)
from inverse_dynamics.mathematics.kernels import (
    _add_friction, _frame_jacobian, _mass_and_coriolis, _mass_matrix, _pack, _rnea,
    _rnea_at_frames, _rnea_batch, _rnea_friction, _saturated_batch, _saturated_rnea,
    _saturated_rnea_wrench, _terms_batch, _tip_jacobian, gather_finite)
from inverse_dynamics.mathematics.model import Frame, RobotModel
from numba import types
import numpy as np

_ZERO_GRAVITY = np.zeros(3)
_ZERO_GRAVITY.flags.writeable = False


class PreparedModel:
    """
    A model packed once for the compiled kernels, and the unchecked calls of a hot loop.

    Pinocchio's model/data split: :class:`~inverse_dynamics.mathematics.model.RobotModel` describes
    the robot, this holds what the kernels read. :func:`prepare` returns the one of a model; the
    public functions below use it, and a hot loop (the node's per-message step) calls its
    methods directly, which trust their arguments: float64 arrays of length ``dof``, checked
    once by the caller.
    """

    __slots__ = ('model', 'dof', 'shape', 'effort_limits', '_packed', '_gravity', '_zeros',
                 '__weakref__')

    def __init__(self, model: RobotModel):
        """
        Pack ``model``; prefer :func:`prepare`, which keeps one per model.

        :param model: the robot.
        """
        self.model = model
        self.dof = model.dof
        self.shape = (model.dof,)
        self.effort_limits = model.effort_limits
        self.effort_limits.flags.writeable = False
        self._packed = _pack(model)
        self._gravity = model.gravity
        self._zeros = np.zeros(model.dof)  # never written: qd, qdd or friction left out

    @property
    def packed(self) -> np.ndarray:
        """Return the packed rows, for kernels of other modules built on _frames (not to write)."""
        return self._packed

    def inverse_dynamics_into(self, q, qd, qdd, friction_qd, tau, include_gravity: bool = True):
        """
        Write tau = M(q) qdd + C(q, qd) qd + g(q) + tau_f into ``tau`` (unchecked).

        M includes the armature; tau_f is the friction at ``friction_qd`` (pass ``qd``, or
        zeros to leave friction out; passing zeros as ``qd`` leaves C qd out).

        :param q: joint positions [rad | m].
        :param qd: joint velocities of the rigid-body terms [rad/s | m/s].
        :param qdd: joint accelerations [rad/s^2 | m/s^2].
        :param friction_qd: joint velocities of the friction term [rad/s | m/s].
        :param tau: output efforts [N m | N].
        :param include_gravity: add g(q).
        """
        _rnea(self._packed, self._gravity if include_gravity else _ZERO_GRAVITY,
              q, qd, qdd, friction_qd, tau)

    def saturated_inverse_dynamics(self, q, qd, qdd, friction_qd, tau, saturated,
                                   include_gravity: bool = True) -> int:
        """
        Write tau clipped to the effort limits into ``tau`` (unchecked); flag clipped joints.

        Any buffer of float64 works for the vectors (numpy arrays, views of ``array.array``).

        :param q: joint positions [rad | m].
        :param qd: joint velocities of the rigid-body terms [rad/s | m/s].
        :param qdd: joint accelerations [rad/s^2 | m/s^2].
        :param friction_qd: joint velocities of the friction term [rad/s | m/s].
        :param tau: output efforts [N m | N].
        :param saturated: output bool array, true where tau was clipped.
        :param include_gravity: add g(q).
        :return: the number of clipped joints, or -1 if an effort is not finite (then nothing
            is clipped and ``saturated`` is unchanged).
        """
        return _saturated_rnea(self._packed, self._gravity if include_gravity else _ZERO_GRAVITY,
                               q, qd, qdd, friction_qd, self.effort_limits, tau, saturated)

    def saturated_inverse_dynamics_wrench(self, q, qd, qdd, friction_qd, wrench, in_tip_axes,
                                          tau, saturated, include_gravity: bool = True) -> int:
        """
        As :meth:`saturated_inverse_dynamics`, with J^T ``wrench`` added before the clipping.

        :param wrench: (force [N], torque [N m]) that the last link exerts at its joint
            frame's origin, in base axes or, if ``in_tip_axes``, in that frame's axes.
        :param in_tip_axes: the axes of ``wrench``.
        """
        return _saturated_rnea_wrench(
            self._packed, self._gravity if include_gravity else _ZERO_GRAVITY, q, qd, qdd,
            friction_qd, wrench, in_tip_axes, self.effort_limits, tau, saturated)

    def saturated_batch_into(self, q, qd, qdd, friction_qd, tau, saturated,
                             include_gravity: bool = True) -> int:
        """
        Write saturated tau of many samples (arrays of shape (samples, dof)) into ``tau``.

        :return: how many entries were clipped (flagged in ``saturated``), -1 if one is not
            finite.
        """
        return _saturated_batch(self._packed, self._gravity if include_gravity
                                else _ZERO_GRAVITY, q, qd, qdd, friction_qd,
                                self.effort_limits, tau, saturated)

    def tip_jacobian_into(self, q, in_tip_axes: bool, jacobian):
        """Write the last joint frame's 6 x dof geometric Jacobian into ``jacobian``."""
        _tip_jacobian(self._packed, q, in_tip_axes, jacobian)

    def frame_jacobian_into(self, q, joint: int, placement, in_frame_axes: bool, jacobian):
        """
        Write the 6 x dof geometric Jacobian of a frame's origin into ``jacobian``.

        :param joint: the joint whose link the frame is fixed to (-1: the base).
        :param placement: the frame there, from :func:`frame_placement`.
        """
        _frame_jacobian(self._packed, q, joint, placement, in_frame_axes, jacobian)

    def inverse_dynamics_batch_into(self, q, qd, qdd, friction_qd, tau,
                                    include_gravity: bool = True):
        """Write tau of many samples (arrays of shape (samples, dof)) into ``tau`` (unchecked)."""
        _rnea_batch(self._packed, self._gravity if include_gravity else _ZERO_GRAVITY,
                    q, qd, qdd, friction_qd, tau)

    def friction_into(self, qd, tau):
        """Write the friction efforts at ``qd`` into ``tau`` (unchecked)."""
        tau[:] = 0.0
        _add_friction(self._packed, qd, tau)

    def mass_matrix_into(self, q, mass):
        """Write M(q) into the (dof, dof) array ``mass`` (unchecked)."""
        _mass_matrix(self._packed, q, mass)

    def mass_and_coriolis_into(self, q, qd, mass, coriolis):
        """Write M(q) and C(q, qd) into two (dof, dof) arrays (unchecked)."""
        _mass_and_coriolis(self._packed, q, qd, mass, coriolis)


# One PreparedModel per live model; models compare by identity, and an entry leaves with its
# model. A dictionary lookup costs tens of nanoseconds, repacking microseconds.
_PREPARED = {}


def prepare(model: RobotModel) -> PreparedModel:
    """
    Return the :class:`PreparedModel` of ``model``, packing it on first use.

    :param model: the robot.
    :return: the same object for the same model for as long as the model lives.
    """
    prepared = _PREPARED.get(id(model))
    if prepared is None or prepared.model is not model:
        prepared = PreparedModel(model)
        _PREPARED[id(model)] = prepared
        weakref.finalize(model, _PREPARED.pop, id(model), None)
    return prepared


def _vector(model: RobotModel, name: str, value) -> np.ndarray:
    array = np.ascontiguousarray(value, dtype=np.float64)
    if array.shape != (model.dof,):
        raise ValueError(f'{name}: expected {model.dof} values for joints '
                         f'{", ".join(model.joint_names)}, got shape {array.shape}')
    return array


def _state(prepared: PreparedModel, q, qd, qdd):
    """Return q, qd, qdd as contiguous float64 arrays of the model's size, or raise."""
    # One call for the three: a control loop pays every Python call in microseconds.
    shape = prepared.shape
    q = np.ascontiguousarray(q, dtype=np.float64)
    qd = np.ascontiguousarray(qd, dtype=np.float64)
    qdd = np.ascontiguousarray(qdd, dtype=np.float64)
    if q.shape != shape or qd.shape != shape or qdd.shape != shape:
        for name, value in (('q', q), ('qd', qd), ('qdd', qdd)):
            _vector(prepared.model, name, value)
    return q, qd, qdd


def _samples(model: RobotModel, name: str, value) -> np.ndarray:
    array = np.ascontiguousarray(value, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != model.dof:
        raise ValueError(f'{name}: expected shape (samples, {model.dof}), got {array.shape}')
    return array


def inverse_dynamics(model: RobotModel, q, qd, qdd, include_gravity: bool = True,
                     include_friction: bool = True) -> np.ndarray:
    """
    Return the joint efforts tau = M(q) qdd + C(q, qd) qd + g(q) + tau_f (Newton-Euler).

    M includes the drives' armature and the model's payload; tau_f is the friction effort
    viscous qd + coulomb tanh(qd / s).

    :param model: the robot.
    :param q: joint positions [rad | m], model joint order.
    :param qd: joint velocities [rad/s | m/s].
    :param qdd: joint accelerations [rad/s^2 | m/s^2].
    :param include_gravity: add g(q); false gives M qdd + C qd + tau_f.
    :param include_friction: add tau_f.
    :return: efforts [N m | N], shape (dof,).
    """
    prepared = prepare(model)
    q, qd, qdd = _state(prepared, q, qd, qdd)
    tau = np.empty(prepared.dof)
    gravity = prepared._gravity if include_gravity else _ZERO_GRAVITY
    if include_friction:
        _rnea_friction(prepared._packed, gravity, q, qd, qdd, tau)
    else:
        _rnea(prepared._packed, gravity, q, qd, qdd, prepared._zeros, tau)
    return tau


def inverse_dynamics_batch(model: RobotModel, q, qd, qdd, include_gravity: bool = True,
                           include_friction: bool = True):
    """
    Return tau for many samples at once (one compiled loop; no Python per sample).

    :param model: the robot.
    :param q: joint positions, shape (samples, dof) [rad | m].
    :param qd: joint velocities, shape (samples, dof) [rad/s | m/s].
    :param qdd: joint accelerations, shape (samples, dof) [rad/s^2 | m/s^2].
    :param include_gravity: add g(q).
    :param include_friction: add the friction efforts.
    :return: efforts [N m | N], shape (samples, dof).
    """
    q, qd, qdd = (_samples(model, name, value)
                  for name, value in (('q', q), ('qd', qd), ('qdd', qdd)))
    if not q.shape == qd.shape == qdd.shape:
        raise ValueError(f'q, qd, qdd: shapes differ: {q.shape}, {qd.shape}, {qdd.shape}')
    tau = np.empty(q.shape)
    prepare(model).inverse_dynamics_batch_into(
        q, qd, qdd, qd if include_friction else np.zeros(q.shape), tau, include_gravity)
    return tau


def inverse_dynamics_terms_batch(model: RobotModel, q, qd, qdd):
    """
    Return the four terms of tau for many samples: M qdd, C qd, g and tau_f.

    They sum to :func:`inverse_dynamics_batch` to round-off; M includes the armature.

    :param model: the robot.
    :param q: joint positions, shape (samples, dof) [rad | m].
    :param qd: joint velocities, shape (samples, dof) [rad/s | m/s].
    :param qdd: joint accelerations, shape (samples, dof) [rad/s^2 | m/s^2].
    :return: a dict of arrays of shape (samples, dof) [N m | N]: ``inertial``, ``coriolis``,
        ``gravity``, ``friction``.
    """
    q, qd, qdd = (_samples(model, name, value)
                  for name, value in (('q', q), ('qd', qd), ('qdd', qdd)))
    if not q.shape == qd.shape == qdd.shape:
        raise ValueError(f'q, qd, qdd: shapes differ: {q.shape}, {qd.shape}, {qdd.shape}')
    prepared = prepare(model)
    terms = {name: np.empty(q.shape)
             for name in ('inertial', 'coriolis', 'gravity', 'friction')}
    _terms_batch(prepared._packed, prepared._gravity, q, qd, qdd, terms['inertial'],
                 terms['coriolis'], terms['gravity'], terms['friction'])
    return terms


def mass_matrix(model: RobotModel, q) -> np.ndarray:
    """
    Return the joint-space inertia matrix M(q), symmetric and positive (semi-)definite.

    It is positive definite unless massless links leave a joint without inertia.

    :param model: the robot.
    :param q: joint positions [rad | m].
    :return: M [kg m^2 | kg], shape (dof, dof).
    """
    mass = np.empty((model.dof, model.dof))
    prepare(model).mass_matrix_into(_vector(model, 'q', q), mass)
    return mass


def coriolis_matrix(model: RobotModel, q, qd) -> np.ndarray:
    """
    Return the Coriolis matrix C(q, qd) of Christoffel symbols; C qd is the velocity term.

    :param model: the robot.
    :param q: joint positions [rad | m].
    :param qd: joint velocities [rad/s | m/s].
    :return: C [kg m^2/s | kg/s], shape (dof, dof).
    """
    return mass_and_coriolis(model, q, qd)[1]


def mass_and_coriolis(model: RobotModel, q, qd):
    """
    Return M(q) and C(q, qd) together (M falls out of the computation of C).

    :param model: the robot.
    :param q: joint positions [rad | m].
    :param qd: joint velocities [rad/s | m/s].
    :return: (M, C), each of shape (dof, dof).
    """
    mass = np.empty((model.dof, model.dof))
    coriolis = np.empty((model.dof, model.dof))
    prepare(model).mass_and_coriolis_into(_vector(model, 'q', q), _vector(model, 'qd', qd),
                                          mass, coriolis)
    return mass, coriolis


def gravity_vector(model: RobotModel, q) -> np.ndarray:
    """
    Return the generalized gravity efforts g(q) (the efforts that hold the arm still).

    :param model: the robot.
    :param q: joint positions [rad | m].
    :return: g [N m | N], shape (dof,).
    """
    prepared = prepare(model)
    zero = prepared._zeros
    tau = np.empty(prepared.dof)
    _rnea(prepared._packed, prepared._gravity, _vector(model, 'q', q), zero, zero, zero, tau)
    return tau


TIP_FRAMES = ('base', 'tip')


def _in_tip_axes(frame: str) -> bool:
    if frame not in TIP_FRAMES:
        raise ValueError(f'frame: must be one of {", ".join(TIP_FRAMES)}, got {frame!r}')
    return frame == 'tip'


def tip_jacobian(model: RobotModel, q, frame: str = 'base') -> np.ndarray:
    """
    Return the geometric Jacobian J of the last joint frame's origin, 6 x dof.

    J qd = (v, w): rows 0-2 the linear velocity [m/s] of that origin, rows 3-5 the angular
    velocity [rad/s] of the last link; Pinocchio's ``getJointJacobian`` of the last joint with
    ``LOCAL_WORLD_ALIGNED`` (``frame='base'``) or ``LOCAL`` (``frame='tip'``).

    :param model: the robot.
    :param q: joint positions [rad | m].
    :param frame: ``base`` for base axes, ``tip`` for the last joint frame's axes.
    :return: J [m/rad | 1, rad/rad | rad/m], shape (6, dof).
    """
    jacobian = np.empty((6, model.dof))
    prepare(model).tip_jacobian_into(_vector(model, 'q', q), _in_tip_axes(frame), jacobian)
    return jacobian


FRAME_AXES = ('frame', 'base')


def named_frame(model: RobotModel, frame: str = '') -> Frame:
    """
    Return the frame of ``model`` called ``frame`` (empty: the last joint's).

    :param model: the robot; its frames are every joint's, ``base`` and a URDF's links.
    :param frame: the name.
    :return: the :class:`~inverse_dynamics.mathematics.model.Frame`.
    :raises ValueError: naming the frame and the known ones if it is not one of them.
    """
    if not isinstance(frame, str):
        raise ValueError(f'frame: must be a string (a frame name), got {frame!r}')
    found = model.frames.get(frame or model.joint_names[-1])
    if found is None:
        raise ValueError(f'frame: {frame!r} is not a frame of {model.source} (one of '
                         f'{", ".join(model.frames)})')
    return found


def frame_placement(frame: Frame) -> np.ndarray:
    """Return a frame's pose in its joint's frame as the kernels read it: axes rows, origin."""
    return np.vstack([frame.rotation, frame.translation[None]])


def frame_axes(axes: str) -> bool:
    """Return whether ``axes`` (``frame`` or ``base``) are the frame's own, or raise."""
    if axes not in FRAME_AXES:
        raise ValueError(f'axes: must be one of {", ".join(FRAME_AXES)}, got {axes!r}')
    return axes == 'frame'


def frame_jacobian(model: RobotModel, q, frame: str = '', axes: str = 'base') -> np.ndarray:
    """
    Return the geometric Jacobian J of a named frame's origin, 6 x dof.

    The frame is any frame of the model: a joint's, or one fixed to a joint's link at an offset
    (a URDF link such as ``tool0``); one fixed to the base has J = 0. J qd = (v, w): rows 0-2
    the linear velocity [m/s] of the frame's origin, rows 3-5 the angular velocity [rad/s] of
    its link; Pinocchio's ``getFrameJacobian`` with ``LOCAL_WORLD_ALIGNED`` (``axes='base'``)
    or ``LOCAL`` (``axes='frame'``). Of the last joint's frame, it is :func:`tip_jacobian`.

    :param model: the robot.
    :param q: joint positions [rad | m].
    :param frame: the frame's name (empty: the last joint's).
    :param axes: ``base`` for base axes, ``frame`` for the frame's own.
    :return: J [m/rad | 1, rad/rad | rad/m], shape (6, dof).
    :raises ValueError: for an unknown frame or axes, or a q of the wrong shape.
    """
    found = named_frame(model, frame)
    in_frame_axes = frame_axes(axes)
    jacobian = np.empty((6, model.dof))
    prepare(model).frame_jacobian_into(_vector(model, 'q', q), found.joint,
                                       frame_placement(found), in_frame_axes, jacobian)
    return jacobian


def wrench_efforts(model: RobotModel, q, wrench, frame: str = 'tip') -> np.ndarray:
    """
    Return J^T w: the joint efforts with which the last link exerts the wrench w.

    :param model: the robot.
    :param q: joint positions [rad | m].
    :param wrench: (fx, fy, fz [N], tx, ty, tz [N m]) that the last link exerts on its
        environment, at its joint frame's origin.
    :param frame: the axes of ``wrench``: ``tip`` (the last joint frame's) or ``base``.
    :return: efforts [N m | N], shape (dof,).
    """
    wrench = np.ascontiguousarray(wrench, dtype=np.float64)
    if wrench.shape != (6,):
        raise ValueError(f'wrench: expected 6 values (force, torque), got shape {wrench.shape}')
    return tip_jacobian(model, q, frame).T @ wrench


def friction_vector(model: RobotModel, qd) -> np.ndarray:
    """
    Return the friction efforts tau_f = viscous qd + coulomb tanh(qd / s), per joint.

    It is what the drives must add to move at ``qd``, so it has the sign of qd.

    :param model: the robot.
    :param qd: joint velocities [rad/s | m/s].
    :return: tau_f [N m | N], shape (dof,).
    """
    tau = np.empty(model.dof)
    prepare(model).friction_into(_vector(model, 'qd', qd), tau)
    return tau


# Each kernel's one compiled version: inputs read-only (writable arrays convert), outputs
# writable. The uses are what programs compile up front (compilation.compile_kernels).
_MODEL = argument_type(2)  # the packed rows
_IN = argument_type(1)  # gravity, q, qd, qdd, friction velocities, limits, wrench
_OUT = argument_type(1, writable=True)
_SAMPLES = argument_type(2)
_OUT_SAMPLES = argument_type(2, writable=True)
_MATRIX = argument_type(2, writable=True)
_FLAGS = argument_type(1, types.boolean, writable=True)
register_kernels('joint states', {  # the node's hot path: it compiles these before it starts
    gather_finite: (MESSAGE_BUFFER, argument_type(1, types.intp), _OUT),
    _saturated_rnea: (_MODEL, _IN, _IN, _IN, _IN, _IN, _IN, _OUT, _FLAGS),
})
register_kernels('tip wrench', {
    _saturated_rnea_wrench: (_MODEL, _IN, _IN, _IN, _IN, _IN, _IN, types.boolean, _IN, _OUT,
                             _FLAGS),
})
register_kernels('trajectories', {
    _saturated_batch: (_MODEL, _IN, _SAMPLES, _SAMPLES, _SAMPLES, _SAMPLES, _IN, _OUT_SAMPLES,
                       argument_type(2, types.boolean, writable=True)),
})
register_kernels('one state', {  # compute_torques: M, C, g, tau_f and tau at one state
    _rnea: (_MODEL, _IN, _IN, _IN, _IN, _IN, _OUT),
    _mass_and_coriolis: (_MODEL, _IN, _IN, _MATRIX, _MATRIX),
    _add_friction: (_MODEL, _IN, _OUT),
})
register_kernels('functions', {  # inverse_dynamics(), mass_matrix(), tip_jacobian()
    _rnea_friction: (_MODEL, _IN, _IN, _IN, _IN, _OUT),
    _mass_matrix: (_MODEL, _IN, _MATRIX),
    _tip_jacobian: (_MODEL, _IN, types.boolean, _MATRIX),
    _frame_jacobian: (_MODEL, _IN, types.intp, _SAMPLES, types.boolean, _MATRIX),
})
register_kernels('batches', {
    _rnea_batch: (_MODEL, _IN, _SAMPLES, _SAMPLES, _SAMPLES, _SAMPLES, _OUT_SAMPLES),
})
register_kernels('terms', {
    _rnea_at_frames: (_MODEL, _IN, argument_type(3, writable=True), _MATRIX, _IN, _IN, _IN,
                      _OUT),
    _terms_batch: (_MODEL, _IN, _SAMPLES, _SAMPLES, _SAMPLES, _OUT_SAMPLES, _OUT_SAMPLES,
                   _OUT_SAMPLES, _OUT_SAMPLES),
})
