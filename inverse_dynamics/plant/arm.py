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
The simulated arm: a robot model stepped by MuJoCo, in process, one control period at a time.

:class:`SimulatedArm` builds the MJCF of :func:`~inverse_dynamics.plant.mjcf.simulation_model`
and steps it with a fixed time step (RK4, 1 ms by default). Each :meth:`~SimulatedArm.step`
takes one effort per joint [N m | N] in model order, saturates it at the effort limits (what
the drive applies, through MuJoCo's motors), holds it over the step like a sampled drive, and
adds the package's friction law as a force (friction ``model``, evaluated at the start of the
step) and an external wrench on a named link (MuJoCo's ``xfrc_applied``, kept in base axes
over the step). :meth:`~SimulatedArm.measure` reads the joint state a torque-sensing driver
reports (position, velocity, applied effort), with optional Gaussian noise per field.

After ``mj_step`` with RK4, MuJoCo's body poses belong to the last integration stage, not to
the new positions; :meth:`~SimulatedArm.link_pose` recomputes the kinematics before reading
them. Units: s, rad, m, N m, N.

mujoco is imported when a :class:`SimulatedArm` is made (``pip install mujoco``). Its
warnings, which MuJoCo would print and append to ``MUJOCO_LOG.TXT`` in the working directory,
go to the ``inverse_dynamics.plant`` logger instead, unless the process installed a MuJoCo
warning handler of its own.
"""

from dataclasses import dataclass
import logging
import math
from typing import Optional, Sequence, Tuple

from inverse_dynamics.mathematics.compilation import argument_type, register_kernels
from inverse_dynamics.mathematics.dynamics import prepare
from inverse_dynamics.mathematics.model import ConfigError, MAGNITUDE_LIMIT, RobotModel
from inverse_dynamics.plant.mjcf import DEFAULT_TIMESTEP, simulation_model
from numba import njit
import numpy as np

MUJOCO_HINT = ('the simulated arm needs MuJoCo: pip install mujoco (or run make in the '
               'inverse_dynamics repository)')
WRENCH_AXES = ('link', 'base')
_LOGGER = logging.getLogger('inverse_dynamics.plant')
HUGE = 1e10  # MuJoCo's mjMAXVAL: a state or acceleration beyond it is a diverged simulation


# Compiled: a step's own work around mj_step is a few small-vector operations, which cost
# several microseconds each as numpy calls.
@njit(cache=True)
def _saturate(effort, limits, out):
    """Write effort clipped to +-limits into out; return 0, 1 (non-finite) or 2 (too large)."""
    for i in range(effort.shape[0]):
        if not math.isfinite(effort[i]):
            return 1
        if abs(effort[i]) > MAGNITUDE_LIMIT:
            return 2
    for i in range(effort.shape[0]):
        out[i] = min(max(effort[i], -limits[i]), limits[i])
    return 0


@njit(cache=True)
def _diverged(position, velocity, acceleration):
    """Return whether a position, velocity or acceleration is non-finite or beyond HUGE."""
    for values in (position, velocity, acceleration):
        for i in range(values.shape[0]):
            if not abs(values[i]) <= HUGE:
                return True
    return False


register_kernels('simulated arm', {
    _saturate: (argument_type(1), argument_type(1), argument_type(1, writable=True)),
    _diverged: (argument_type(1), argument_type(1), argument_type(1)),
})


class UnstableSimulation(RuntimeError):
    """MuJoCo met a non-finite or huge acceleration: the state is no longer meaningful."""


def import_mujoco():
    """
    Return the ``mujoco`` module, or raise a ConfigError that says how to install it.

    :return: the module.
    :raises ConfigError: if mujoco cannot be imported.
    """
    try:
        import mujoco
    except ImportError as error:
        raise ConfigError(f'{MUJOCO_HINT} ({error})') from error
    if mujoco.get_mju_user_warning() is None:
        mujoco.set_mju_user_warning(_log_warning)
    return mujoco


def _log_warning(text: str):
    _LOGGER.warning('MuJoCo: %s', text)


@dataclass(frozen=True)
class Measurement:
    """One joint state as a driver reports it, model order: time [s] and three vectors."""

    time: float
    position: np.ndarray  # [rad | m]
    velocity: np.ndarray  # [rad/s | m/s]
    effort: np.ndarray  # the applied effort [N m | N]


def _noise_levels(noise) -> np.ndarray:
    levels = np.zeros(3) if noise is None else np.array(noise, dtype=float).reshape(-1)
    if levels.shape != (3,) or not np.isfinite(levels).all() or (levels < 0.0).any():
        raise ConfigError('noise: must be three standard deviations >= 0 (position [rad | m], '
                          f'velocity [rad/s | m/s], effort [N m | N]), got {noise!r}')
    return levels


class SimulatedArm:
    """
    A robot model simulated by MuJoCo with a fixed time step, driven by joint efforts.

    Example (gravity compensation holds the arm)::

        from inverse_dynamics import inverse_dynamics, load_model
        from inverse_dynamics.plant import SimulatedArm

        model = load_model('config/seed_robot.yaml')
        arm = SimulatedArm(model, initial_positions=[0.3, -0.5, 0.1, 0.4, -0.2, 0.7])
        for _ in range(1000):  # 1 s
            arm.step(inverse_dynamics(model, arm.position, arm.velocity, [0.0] * 6))
    """

    def __init__(self, model: RobotModel, timestep: float = DEFAULT_TIMESTEP,
                 friction: str = 'model', integrator: str = 'RK4',
                 initial_positions: Optional[Sequence[float]] = None,
                 noise: Optional[Sequence[float]] = None, seed: Optional[int] = None):
        """
        Build the MuJoCo model of ``model`` and place the arm at rest.

        :param model: the robot (a robot file's, a URDF's, or parameters').
        :param timestep: the integration step [s] (one :meth:`step`).
        :param friction: ``model`` (the package's law as a force), ``mujoco`` (MuJoCo's
            damping and frictionloss) or ``none``; see :mod:`inverse_dynamics.plant.mjcf`.
        :param integrator: ``RK4``, ``Euler`` or ``implicitfast``.
        :param initial_positions: joint positions [rad | m] at the start (None: zeros).
        :param noise: standard deviations of the Gaussian noise :meth:`measure` adds to
            position [rad | m], velocity [rad/s | m/s] and effort [N m | N] (None: none).
        :param seed: of the noise generator (None: fresh entropy).
        :raises ConfigError: for a bad argument, naming it; or if mujoco is missing.
        """
        mujoco = import_mujoco()
        self._mujoco = mujoco
        self.simulation = simulation_model(model, friction, timestep, integrator)
        self.warnings = self.simulation.warnings
        self.model = model
        self.joint_names = model.joint_names
        self.dof = model.dof
        self.mj_model = mujoco.MjModel.from_xml_string(self.simulation.xml)
        # A diverging arm raises UnstableSimulation instead of being reset to q = 0 unasked.
        self.mj_model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self.mj_data = mujoco.MjData(self.mj_model)
        # MuJoCo numbers bodies depth first: the payload's body comes before the next link's.
        self._bodies = [mujoco.mj_name2id(self.mj_model, mujoco.mjtObj.mjOBJ_BODY, name)
                        for name in self.joint_names]
        self.timestep = float(timestep)
        self._limits = model.effort_limits
        self._friction = (friction == 'model' and any(
            joint.viscous_friction or joint.coulomb_friction for joint in model.joints))
        self._prepared = prepare(self.simulation.model)
        self._friction_effort = np.zeros(self.dof)
        self._applied = np.zeros(self.dof)
        self._noise = _noise_levels(noise)
        self._generator = np.random.default_rng(seed)
        self._wrench = None  # (body id, force, torque, point) in the link's frame, or base axes
        self._kinematics_current = False
        # MjData's arrays, looked up once: each attribute access costs a microsecond.
        data = self.mj_data
        self._qpos, self._qvel, self._qacc = data.qpos, data.qvel, data.qacc
        self._ctrl = data.ctrl
        self._qfrc_applied = data.qfrc_applied
        self.steps = 0
        self.set_state(np.zeros(self.dof) if initial_positions is None else initial_positions)

    # State ---------------------------------------------------------------------------------

    def _vector(self, value, name: str) -> np.ndarray:
        vector = np.asarray(value, dtype=float)
        if vector.shape != (self.dof,):
            vector = vector.reshape(-1)
            if vector.shape != (self.dof,):
                raise ValueError(f'{name}: expected {self.dof} values for joints '
                                 f'{", ".join(self.joint_names)}, got {np.shape(value)}')
        # One sum instead of np.isfinite(...).all(): this runs every step.
        if not math.isfinite(float(vector.sum())) and not np.isfinite(vector).all():
            raise ValueError(f'{name}: must be finite, got {vector.tolist()}')
        return vector

    def set_state(self, position, velocity=None):
        """
        Place the arm at ``position`` moving at ``velocity`` (None: at rest); time goes on.

        :param position: joint positions [rad | m], model order.
        :param velocity: joint velocities [rad/s | m/s].
        """
        data = self.mj_data
        data.qpos[:] = self._vector(position, 'position')
        data.qvel[:] = 0.0 if velocity is None else self._vector(velocity, 'velocity')
        self._mujoco.mj_forward(self.mj_model, data)
        self._kinematics_current = True

    @property
    def time(self) -> float:
        """Return the simulated time [s] since the start."""
        return float(self.mj_data.time)

    @property
    def position(self) -> np.ndarray:
        """Return the joint positions [rad | m] (a copy, no noise)."""
        return self.mj_data.qpos.copy()

    @property
    def velocity(self) -> np.ndarray:
        """Return the joint velocities [rad/s | m/s] (a copy, no noise)."""
        return self.mj_data.qvel.copy()

    @property
    def effort(self) -> np.ndarray:
        """Return the effort the drives applied over the last step [N m | N] (saturated)."""
        return self._applied.copy()

    def measure(self) -> Measurement:
        """Return the joint state a driver reports, with the configured noise added."""
        fields = [self.mj_data.qpos.copy(), self.mj_data.qvel.copy(), self._applied.copy()]
        for values, level in zip(fields, self._noise):
            if level:
                values += self._generator.normal(0.0, level, self.dof)
        return Measurement(self.time, *fields)

    # Motion --------------------------------------------------------------------------------

    def _drive(self, effort):
        """Set the actuators, the friction force and the wrench for the state now."""
        if effort is None:
            self._applied[:] = 0.0
        else:
            values = np.asarray(effort, dtype=np.float64)
            if values.shape != (self.dof,):
                values = self._vector(effort, 'effort')
            status = _saturate(values, self._limits, self._applied)
            if status == 1:
                raise ValueError(f'effort: must be finite, got {values.tolist()}')
            if status == 2:  # MuJoCo would replace it with zero, and only warn
                raise ValueError(f'effort: must be at most {MAGNITUDE_LIMIT:.0e} in magnitude, '
                                 f'got {values.tolist()}')
        self._ctrl[:] = self._applied
        if self._friction:
            self._prepared.friction_into(self._qvel, self._friction_effort)
            np.negative(self._friction_effort, out=self._qfrc_applied)
        if self._wrench is not None:
            self._apply_wrench()

    def acceleration(self, effort=None) -> np.ndarray:
        """
        Return the joint accelerations that ``effort`` gives the arm now (MuJoCo's forward).

        :param effort: joint efforts [N m | N], model order (None: zero), saturated as by
            :meth:`step`.
        :return: qdd [rad/s^2 | m/s^2]; the state does not change.
        """
        self._drive(effort)
        self._mujoco.mj_forward(self.mj_model, self.mj_data)
        self._kinematics_current = True
        return self.mj_data.qacc.copy()

    def step(self, effort=None) -> np.ndarray:
        """
        Apply ``effort`` over one time step and advance the simulation.

        :param effort: joint efforts [N m | N], model order (None: zero).
        :return: the applied efforts (saturated at the effort limits).
        :raises ValueError: if ``effort`` has the wrong length, a non-finite value or one
            beyond 1e9.
        :raises UnstableSimulation: if the state became non-finite or huge (the arm diverged);
            :meth:`set_state` makes it usable again.
        """
        self._drive(effort)
        data = self.mj_data
        self._mujoco.mj_step(self.mj_model, data)
        if _diverged(self._qpos, self._qvel, self._qacc):
            raise UnstableSimulation(
                f'the simulation diverged at t = {data.time:.6g} s (a non-finite or huge '
                'acceleration): the efforts do not hold the arm')
        self._kinematics_current = False
        self.steps += 1
        return self._applied.copy()

    def run(self, controller, duration: float) -> np.ndarray:
        """
        Step for ``duration`` [s] with ``effort = controller(arm)`` before each step.

        :param controller: a function of this arm returning the efforts (or None).
        :param duration: how long [s]; rounded to whole steps.
        :return: the joint positions after each step, shape (steps, dof).
        """
        steps = int(round(duration / self.timestep))
        positions = np.empty((steps, self.dof))
        for index in range(steps):
            self.step(controller(self))
            positions[index] = self.mj_data.qpos
        return positions

    # Links and wrenches ----------------------------------------------------------------------

    def _update_kinematics(self):
        if not self._kinematics_current:
            self._mujoco.mj_kinematics(self.mj_model, self.mj_data)
            self._mujoco.mj_comPos(self.mj_model, self.mj_data)
            self._kinematics_current = True

    def _frame(self, link: str):
        found = self.model.frames.get(link) if isinstance(link, str) else None
        if found is None or found.joint < 0:
            moving = [name for name, frame in self.model.frames.items() if frame.joint >= 0]
            raise ValueError(f'link: {link!r} is not a link of the chain that moves (one of '
                             f'{", ".join(moving)})')
        return found

    def link_pose(self, link: str) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the pose of a link's frame in the base frame, at the current positions.

        :param link: a frame of the model fixed to a moving link: a joint's name, or a URDF
            link folded into it.
        :return: (rotation 3x3: the frame's axes in base axes, origin [m]).
        """
        frame = self._frame(link)
        self._update_kinematics()
        body = self._bodies[frame.joint]
        rotation = self.mj_data.xmat[body].reshape(3, 3)
        return rotation @ frame.rotation, self.mj_data.xpos[body] + rotation @ frame.translation

    def set_wrench(self, link: str, force, torque=(0.0, 0.0, 0.0), axes: str = 'link'):
        """
        Push the arm: apply a wrench to ``link`` at its frame's origin until cleared.

        :param link: a frame fixed to a moving link (see :meth:`link_pose`).
        :param force: [N], the force the environment exerts on the link.
        :param torque: [N m], the torque it exerts.
        :param axes: ``link`` (the force and torque are in the frame's axes, turning with it)
            or ``base``.
        """
        frame = self._frame(link)
        if axes not in WRENCH_AXES:
            raise ValueError(f'axes: must be one of {", ".join(WRENCH_AXES)}, got {axes!r}')
        force = np.array(force, dtype=float).reshape(-1)
        torque = np.array(torque, dtype=float).reshape(-1)
        if force.shape != (3,) or torque.shape != (3,) or not (
                np.isfinite(force).all() and np.isfinite(torque).all()):
            raise ValueError(f'force, torque: must be 3 finite numbers each, got '
                             f'{force.tolist()}, {torque.tolist()}')
        if axes == 'link':
            force, torque = frame.rotation @ force, frame.rotation @ torque
        self._wrench = (self._bodies[frame.joint], force, torque, frame.translation,
                        axes == 'link')
        self._apply_wrench()

    def clear_wrench(self):
        """Remove the external wrench."""
        self._wrench = None
        self.mj_data.xfrc_applied[:] = 0.0

    def _apply_wrench(self):
        """Write the wrench into xfrc_applied: base axes, about the body's centre of mass."""
        body, force, torque, point, in_link_axes = self._wrench
        self._update_kinematics()
        data = self.mj_data
        rotation = data.xmat[body].reshape(3, 3)
        if in_link_axes:
            force, torque = rotation @ force, rotation @ torque
        lever = data.xpos[body] + rotation @ point - data.xipos[body]
        data.xfrc_applied[:] = 0.0
        data.xfrc_applied[body, :3] = force
        # By hand: np.cross of two 3-vectors costs some ten microseconds, a step about 15.
        data.xfrc_applied[body, 3] = torque[0] + lever[1] * force[2] - lever[2] * force[1]
        data.xfrc_applied[body, 4] = torque[1] + lever[2] * force[0] - lever[0] * force[2]
        data.xfrc_applied[body, 5] = torque[2] + lever[0] * force[1] - lever[1] * force[0]
