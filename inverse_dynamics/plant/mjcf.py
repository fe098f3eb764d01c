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
A robot model as MuJoCo's MJCF: the same bodies, joints, inertias, drives and gravity.

The mapping (SI units, MuJoCo's world is the model's base frame):

- Joint ``i`` becomes body ``i``, named after the joint, nested in body ``i - 1``: ``pos`` is
  the joint's ``origin_xyz`` [m], ``quat`` its ``origin_rpy`` (R = Rz Ry Rx), and the body
  holds a ``hinge`` (revolute) or ``slide`` (prismatic) joint of the same name along ``axis``
  with the joint's ``armature`` [kg m^2 | kg]. The link's mass [kg], centre of mass [m] and
  inertia [kg m^2] become the body's ``inertial``, given by its principal moments
  (``diaginertia``) and axes (``quat``) so that MuJoCo checks exactly these numbers.
- The payload is a jointless child body (``payload``) of its joint's body, with its own
  inertial; MuJoCo welds it to that link, as the model merges it.
- One ``motor`` actuator per joint (gear 1, named after the joint) drives it; a finite
  ``effort_limit`` [N m | N] becomes its ``ctrlrange``, so MuJoCo saturates the command.
- Friction (:data:`FRICTION_MODES`): ``model`` leaves it out of the MJCF, for the plant to
  apply the package's law viscous qd + coulomb tanh(qd / s) as a force; ``mujoco`` maps it to
  MuJoCo's own ``damping`` (viscous, the same law) and ``frictionloss`` (a dry-friction
  constraint with stiction, not a tanh); ``none`` drops it.
- ``gravity`` [m/s^2] is the option of the same name; no geometry, no contacts, no joint
  limits (the model has none).

MuJoCo refuses two kinds of inertia the model accepts: principal moments that violate the
triangle inequality A + B >= C (the seed robot's Izz-only links, exact for rotation about
their z axis alone), and moving bodies without mass or inertia (massless links). Such bodies
are padded (:func:`padded_model`) and the padding is reported with its effect on M, C and g,
measured with the package's own dynamics at sampled configurations. Padding at round-off level
(a tensor on the triangle's edge, such as a thin plate) is silent.

Imports numpy and the core only; MuJoCo itself is needed to load the result
(:mod:`inverse_dynamics.plant.arm`).
"""

from dataclasses import dataclass, replace
import math
from typing import Tuple
from xml.etree import ElementTree

from inverse_dynamics.mathematics.dynamics import gravity_vector, mass_matrix
from inverse_dynamics.mathematics.model import ConfigError, Payload, RobotModel, rpy_to_matrix
import numpy as np

FRICTION_MODES = ('model', 'mujoco', 'none')
INTEGRATORS = ('RK4', 'Euler', 'implicitfast')
DEFAULT_TIMESTEP = 0.001  # [s]
# Floors of a body MuJoCo would refuse for having no mass or inertia (it needs more than
# 1e-15): small enough to leave M, C and g unchanged far below any test's tolerance.
MASS_FLOOR = 1e-12  # [kg]
MOMENT_FLOOR = 1e-12  # [kg m^2], per principal moment
# A triangle-inequality deficit below this share of the largest moment is round-off: padded
# without a warning.
ROUND_OFF = 1e-9
PAYLOAD_BODY = 'payload'
_SAMPLES = 32  # configurations at which the padding's effect on M and g is measured
# Changes of M or g below this share of their largest entry are round-off ("unchanged").
_UNCHANGED = 1e-12


@dataclass(frozen=True)
class Padding:
    """How one body's inertial was changed for MuJoCo: its name and what was raised."""

    body: str
    moments: float  # largest raise of a principal moment [kg m^2]
    mass: float  # the mass added [kg]

    def describe(self) -> str:
        """Return the change in words."""
        parts = []
        if self.moments:
            parts.append(f'principal moments raised by up to {self.moments:.3g} kg m^2')
        if self.mass:
            parts.append(f'mass 0 -> {self.mass:.3g} kg')
        return f'{self.body}: {", ".join(parts)}'


@dataclass(frozen=True)
class SimulationModel:
    """The MJCF of a model and what it changed: the text, the padded model and the notes."""

    xml: str
    model: RobotModel  # the model MuJoCo simulates: the input with the padding applied
    padding: Tuple[Padding, ...]
    warnings: Tuple[str, ...]
    friction: str
    timestep: float
    integrator: str


def _number(value: float) -> str:
    return repr(float(value))


def _numbers(values) -> str:
    return ' '.join(_number(value) for value in np.ravel(values))


def matrix_to_quaternion(rotation) -> np.ndarray:
    """
    Return the unit quaternion (w, x, y, z) of a rotation matrix, MuJoCo's convention.

    :param rotation: a 3x3 rotation matrix.
    :return: the quaternion with w >= 0.
    """
    r = np.asarray(rotation, dtype=float)
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    # Shepperd's method: divide by the largest of the four candidates, never by a small one.
    candidates = (trace, r[0, 0], r[1, 1], r[2, 2])
    largest = int(np.argmax(candidates))
    if largest == 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        quaternion = [s / 4, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s,
                      (r[1, 0] - r[0, 1]) / s]
    elif largest == 1:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        quaternion = [(r[2, 1] - r[1, 2]) / s, s / 4, (r[0, 1] + r[1, 0]) / s,
                      (r[0, 2] + r[2, 0]) / s]
    elif largest == 2:
        s = 2.0 * math.sqrt(1.0 - r[0, 0] + r[1, 1] - r[2, 2])
        quaternion = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, s / 4,
                      (r[1, 2] + r[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 - r[0, 0] - r[1, 1] + r[2, 2])
        quaternion = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s,
                      (r[1, 2] + r[2, 1]) / s, s / 4]
    quaternion = np.array(quaternion)
    quaternion /= np.linalg.norm(quaternion)
    return -quaternion if quaternion[0] < 0.0 else quaternion


def principal_axes(inertia) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the principal moments (ascending) and axes of an inertia tensor.

    :param inertia: a symmetric 3x3 tensor [kg m^2].
    :return: (moments [kg m^2], rotation whose columns are the axes; a proper rotation).
    """
    moments, axes = np.linalg.eigh(np.asarray(inertia, dtype=float))
    if np.linalg.det(axes) < 0.0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def _padded_moments(moments: np.ndarray, moving: bool) -> np.ndarray:
    """Return principal moments (ascending) raised just enough for MuJoCo to accept them."""
    a, b, c = (max(float(value), 0.0) for value in moments)  # eigh round-off below zero
    if moving:
        a, b, c = (max(value, MOMENT_FLOOR) for value in (a, b, c))
    deficit = c - a - b
    if deficit > 0.0:
        a += deficit / 2.0
        b = c - a
        while a + b < c:  # MuJoCo compares exactly these floats
            b = np.nextafter(b, math.inf)
    return np.array([a, b, c])


def _pad_body(name: str, mass: float, inertia: np.ndarray, moving: bool):
    """Return (mass, inertia, Padding or None, warn) of one body made acceptable to MuJoCo."""
    moments, axes = principal_axes(inertia)
    padded = _padded_moments(moments, moving)
    added = MASS_FLOOR if moving and mass < MASS_FLOOR else 0.0
    raised = float(np.max(padded - np.maximum(moments, 0.0)))
    if not added and raised <= 0.0:
        return mass, inertia, None, False
    scale = max(float(np.max(np.abs(moments))), MOMENT_FLOOR)
    warn = bool(added) or raised > ROUND_OFF * scale
    new_inertia = axes @ np.diag(padded) @ axes.T
    return mass + added, (new_inertia + new_inertia.T) / 2.0, Padding(name, raised, added), warn


def padded_model(model: RobotModel) -> Tuple[RobotModel, Tuple[Padding, ...], Tuple[str, ...]]:
    """
    Return ``model`` with the inertias MuJoCo refuses padded, the paddings and the warnings.

    :param model: the robot.
    :return: (the padded model, one :class:`Padding` per changed body, warnings: one line
        saying which bodies were padded by how much and how that changes M, C and g).
    """
    joints, paddings, warned = [], [], []
    for joint in model.joints:
        mass, inertia, padding, warn = _pad_body(joint.name, joint.mass, joint.inertia, True)
        if padding is not None:
            paddings.append(padding)
            if warn:
                warned.append(padding)
            inertia = _frozen(inertia)
        joints.append(replace(joint, mass=mass, inertia=inertia) if padding else joint)
    payload = model.payload
    if payload is not None:
        mass, inertia, padding, warn = _pad_body(PAYLOAD_BODY, payload.mass, payload.inertia,
                                                 False)
        if padding is not None:
            paddings.append(padding)
            if warn:
                warned.append(padding)
            payload = Payload(mass=mass, com=payload.com, inertia=_frozen(inertia),
                              joint=payload.joint, frame=payload.frame)
    padded = replace(model, joints=tuple(joints), payload=payload)
    if not warned:
        return padded, tuple(paddings), ()
    return padded, tuple(paddings), (_padding_warning(model, padded, warned),)


def _frozen(values) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.flags.writeable = False
    return array


def _padding_warning(model: RobotModel, padded: RobotModel, paddings) -> str:
    """Return one line: which bodies were padded, and the effect on M, C and g."""
    generator = np.random.default_rng(0)
    mass_change = gravity_change = mass_scale = gravity_scale = 0.0
    for _ in range(_SAMPLES):
        q = generator.uniform(-math.pi, math.pi, model.dof)
        original, changed = mass_matrix(model, q), mass_matrix(padded, q)
        mass_change = max(mass_change, float(np.abs(changed - original).max()))
        mass_scale = max(mass_scale, float(np.abs(original).max()))
        original, changed = gravity_vector(model, q), gravity_vector(padded, q)
        gravity_change = max(gravity_change, float(np.abs(changed - original).max()))
        gravity_scale = max(gravity_scale, float(np.abs(original).max()))

    def effect(change, scale, unit):
        if change <= _UNCHANGED * max(scale, 1e-300):
            return f'unchanged (differences at most {change:.1e} {unit})'
        return f'changed by up to {change:.3g} {unit} ({change / scale:.1e} of its largest entry)'

    return (f'{model.source}: MuJoCo refuses these inertias, so the plant pads them: '
            f'{"; ".join(padding.describe() for padding in paddings)}. At {_SAMPLES} sampled '
            f'configurations M (and so C) is {effect(mass_change, mass_scale, "kg m^2 | kg")}, '
            f'g is {effect(gravity_change, gravity_scale, "N m | N")}')


def _inertial(parent: ElementTree.Element, mass: float, com, inertia):
    moments, axes = principal_axes(inertia)
    ElementTree.SubElement(parent, 'inertial', pos=_numbers(com), mass=_number(mass),
                           quat=_numbers(matrix_to_quaternion(axes)),
                           diaginertia=_numbers(np.maximum(moments, 0.0)))


def _check_choice(value, choices, name: str):
    if value not in choices:
        raise ConfigError(f'{name}: must be one of {", ".join(choices)}, got {value!r}')
    return value


def simulation_model(model: RobotModel, friction: str = 'model',
                     timestep: float = DEFAULT_TIMESTEP,
                     integrator: str = 'RK4') -> SimulationModel:
    """
    Return the MJCF of ``model`` (see the module docstring) and what it changed.

    :param model: the robot (from a robot file, a URDF or parameters).
    :param friction: one of :data:`FRICTION_MODES`.
    :param timestep: MuJoCo's integration step [s], > 0.
    :param integrator: one of :data:`INTEGRATORS` (MuJoCo's names).
    :return: a :class:`SimulationModel`; the joints are in model order, and joint ``i`` is
        MuJoCo's joint, degree of freedom and actuator ``i``.
    :raises ConfigError: for an unknown friction mode or integrator, or a bad time step.
    """
    _check_choice(friction, FRICTION_MODES, 'friction')
    _check_choice(integrator, INTEGRATORS, 'integrator')
    if isinstance(timestep, bool) or not isinstance(timestep, (int, float)) \
            or not math.isfinite(timestep) or timestep <= 0.0:
        raise ConfigError(f'timestep: must be a number > 0 [s], got {timestep!r}')
    padded, paddings, warnings = padded_model(model)
    root = ElementTree.Element('mujoco', model=_model_name(model.source))
    ElementTree.SubElement(root, 'compiler', angle='radian', autolimits='true')
    ElementTree.SubElement(root, 'option', timestep=_number(timestep), integrator=integrator,
                           gravity=_numbers(padded.gravity))
    parent = ElementTree.SubElement(root, 'worldbody')
    actuators = ElementTree.SubElement(root, 'actuator')
    payload = padded.payload
    for index, joint in enumerate(padded.joints):
        body = ElementTree.SubElement(
            parent, 'body', name=joint.name, pos=_numbers(joint.origin_xyz),
            quat=_numbers(matrix_to_quaternion(rpy_to_matrix(joint.origin_rpy))))
        attributes = {'name': joint.name, 'type': 'slide' if joint.is_prismatic else 'hinge',
                      'axis': _numbers(joint.axis), 'armature': _number(joint.armature)}
        if friction == 'mujoco':
            attributes.update(damping=_number(joint.viscous_friction),
                              frictionloss=_number(joint.coulomb_friction))
        ElementTree.SubElement(body, 'joint', attributes)
        _inertial(body, joint.mass, joint.com, joint.inertia)
        if payload is not None and payload.joint == index:
            carried = ElementTree.SubElement(body, 'body', name=PAYLOAD_BODY)
            _inertial(carried, payload.mass, payload.com, payload.inertia)
        motor = {'name': joint.name, 'joint': joint.name, 'gear': '1'}
        if math.isfinite(joint.effort_limit):
            motor['ctrlrange'] = _numbers([-joint.effort_limit, joint.effort_limit])
        ElementTree.SubElement(actuators, 'motor', motor)
        parent = body
    ElementTree.indent(root)
    return SimulationModel(xml=ElementTree.tostring(root, encoding='unicode'), model=padded,
                           padding=paddings, warnings=warnings, friction=friction,
                           timestep=float(timestep), integrator=integrator)


def _model_name(source: str) -> str:
    name = source.replace('\\', '/').rsplit('/', 1)[-1]
    return name.rsplit('.', 1)[0] or 'robot'


def urdf_for_mujoco(xml) -> str:
    """
    Return a URDF that MuJoCo loads by itself: geometry and drive elements stripped.

    ``visual`` and ``collision`` (meshes MuJoCo would look for), ``transmission``, ``gazebo``
    and ``ros2_control`` are removed, and a ``<mujoco><compiler discardvisual="true"
    fusestatic="false"/></mujoco>`` element keeps every link a body of its own name. MuJoCo
    then reads the links, joints and inertials itself: an independent reading of the file.

    :param xml: the URDF document (``str`` or ``bytes``).
    :return: the stripped document.
    :raises ConfigError: if it is not XML with a ``robot`` root.
    """
    try:
        root = ElementTree.fromstring(xml)
    except ElementTree.ParseError as error:
        raise ConfigError(f'urdf: not well-formed XML: {error}') from error
    if root.tag != 'robot':
        raise ConfigError(f'urdf: the root element must be robot, got {root.tag!r}')
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in ('visual', 'collision', 'transmission', 'gazebo', 'ros2_control',
                             'mujoco'):
                parent.remove(child)
    extension = ElementTree.Element('mujoco')
    ElementTree.SubElement(extension, 'compiler', discardvisual='true', fusestatic='false')
    root.insert(0, extension)
    return ElementTree.tostring(root, encoding='unicode')
