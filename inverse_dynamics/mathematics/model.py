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
Robot model: a serial chain of revolute and prismatic joints, built and validated once.

Conventions (URDF, REP 103, SI units: m, rad, kg, kg m^2, m/s^2, N, N m):

- Joint ``i`` has an origin (``origin_xyz`` [m], ``origin_rpy`` [rad], fixed-axis roll-pitch-yaw,
  R = Rz(yaw) Ry(pitch) Rx(roll)) relative to the frame of joint ``i - 1`` (the base frame for
  the first joint) at q = 0, and a unit ``axis`` in its own frame.
- Joint ``i`` carries its child link: ``mass`` [kg], centre of mass ``com`` [m] in the joint
  frame, and the inertia tensor about the centre of mass in the joint frame [kg m^2].
- Joint ``i``'s drive: ``armature`` [kg m^2 | kg], the rotor inertia reflected through the
  gear, which adds armature q̈ to the effort (and to M's diagonal); and friction, the effort
  the drive must add, with the sign of q̇: tau_f = viscous q̇ + coulomb tanh(q̇ / s), s the
  ``smoothing_velocity`` [rad/s | m/s] (viscous [N m s/rad | N s/m], coulomb [N m | N]).
- One ``payload``, a rigid body fixed to a joint's link (default the last), given in a frame
  of the model (a joint's, or a URDF link's folded into one), is merged into that link.
- ``gravity`` [m/s^2] is given in the base frame.

A model is built from its parameters (:func:`model_from_parameters`): ``joints``, ``gravity``
and one map per joint, nested as in a robot file's ``ros__parameters`` or flat with dotted
names (``joint2.inertia.izz``) as a ROS 2 node sees them. The model knows nothing of parameter
files or node options (:mod:`inverse_dynamics.robot_files.params_file` does). Every check of a
value and its message live here, in the ``check_*`` functions, which the URDF import, the node and
the command-line tools use too.
"""

from dataclasses import dataclass, field, replace
import math
import re
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
JOINT_TYPES = ('revolute', 'prismatic')
INERTIA_KEYS = ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')
_INERTIA_INDICES = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
JOINT_NAME_PATTERN = re.compile(r'[A-Za-z][A-Za-z0-9_]*\Z')  # usable as a ROS parameter name
# Largest negative eigenvalue, relative to max(1, |largest entry|), that an inertia tensor may
# have: round-off below it is not a physical error.
PSD_TOLERANCE = 1e-12
# Largest magnitude of any model number in SI units. Beyond it the products in M and g
# (mass x length^2, over a chain) could overflow float64 for ordinary joint states; no real arm
# comes near it.
MAGNITUDE_LIMIT = 1e9
DEFAULT_SMOOTHING_VELOCITY = 0.01  # [rad/s | m/s] of the Coulomb friction's tanh
BASE_FRAME = 'base'


@dataclass(frozen=True)
class ModelKey:
    """One parameter of the robot model: its name, default (None: required) and meaning."""

    name: str
    default: Any
    description: str


# The model's parameters: the top-level ones, and those of each joint (``<joint>.<name>``).
# The node declares and describes exactly these; the table of doc/robot_file.md lists them.
TOP_LEVEL_KEYS = (
    ModelKey('joints', None,
             'Ordered joint names of the serial chain, base to tip (the order of every output).'),
    ModelKey('gravity', list(DEFAULT_GRAVITY), 'Gravity vector [m/s^2] in the base frame.'),
    ModelKey('planar_inertias', False,
             'true: every revolute axis is parallel to one base direction (checked), so only '
             'the inertia about it acts, and inertias beyond a rigid body (Izz only) are '
             'intended: noted, not warned about.'),
)
PAYLOAD_KEYS = (
    ModelKey('payload.mass', 0.0, 'Payload mass [kg] (0: no payload).'),
    ModelKey('payload.com', [0.0, 0.0, 0.0],
             'Payload centre of mass [m] in the frame of payload.joint.'),
) + tuple(
    ModelKey(f'payload.inertia.{key}', 0.0, f'Payload inertia tensor element {key} [kg m^2] '
                                            'about its centre of mass, in that frame.')
    for key in INERTIA_KEYS
) + (
    ModelKey('payload.joint', '',
             'The joint whose link carries the payload (empty: the last joint); with a URDF '
             'model also a link of the chain, such as tool0.'),
)
JOINT_KEYS = (
    ModelKey('type', None, 'Joint type: revolute or prismatic.'),
    ModelKey('axis', None, 'Joint axis (unit vector, normalized on load) in the joint frame.'),
    ModelKey('origin_xyz', [0.0, 0.0, 0.0],
             'Joint origin [m] in the previous joint frame (the base for the first joint).'),
    ModelKey('origin_rpy', [0.0, 0.0, 0.0],
             'Joint origin roll, pitch, yaw [rad] (fixed axes) in the previous joint frame.'),
    ModelKey('mass', None, 'Mass [kg] of the link this joint moves.'),
    ModelKey('com', [0.0, 0.0, 0.0], 'Centre of mass [m] of the link, in the joint frame.'),
) + tuple(
    ModelKey(f'inertia.{key}', 0.0, f'Inertia tensor element {key} [kg m^2] about the centre of '
                                    'mass, in the joint frame.')
    for key in INERTIA_KEYS
) + (
    ModelKey('effort_limit', math.inf,
             'Effort limit [N m | N]; published efforts are saturated to +-this value '
             '(inf: none).'),
    ModelKey('armature', 0.0,
             'Reflected rotor inertia [kg m^2 | kg] of the drive: adds armature qdd to the '
             'effort and to the diagonal of M.'),
    ModelKey('friction.viscous', 0.0,
             'Viscous friction coefficient [N m s/rad | N s/m], >= 0: adds viscous qd.'),
    ModelKey('friction.coulomb', 0.0,
             'Coulomb friction [N m | N], >= 0: adds coulomb tanh(qd / smoothing_velocity).'),
    ModelKey('friction.smoothing_velocity', DEFAULT_SMOOTHING_VELOCITY,
             "Velocity scale [rad/s | m/s] of the Coulomb term's tanh, > 0."),
    ModelKey('collision_threshold', 0.0,
             'Collision threshold [N m | N], >= 0: an external effort (external_torques) '
             'beyond +-this is a collision (0: this joint does not trigger one).'),
)
_JOINT_KEY_NAMES = tuple(key.name for key in JOINT_KEYS)
_PLAIN_JOINT_KEY_NAMES = tuple(name for name in _JOINT_KEY_NAMES
                               if not name.startswith('inertia.'))
RESERVED_NAMES = frozenset(key.name for key in TOP_LEVEL_KEYS) | {'payload'}


class ConfigError(ValueError):
    """A robot configuration that cannot be used; the message names the source and parameter."""


# Checks ---------------------------------------------------------------------------------------
# Each takes the value and ``where`` (``'<source>: <parameter>'``) and returns the checked value
# or raises ConfigError('<where>: <what was expected>, got <value>').


def check_number(value, where: str, minimum: Optional[float] = None,
                 limit: Optional[float] = MAGNITUDE_LIMIT) -> float:
    """
    Return ``value`` as a finite float, or raise ConfigError naming ``where``.

    :param value: a number (int or float; bool is not a number).
    :param where: ``'<source>: <parameter>'`` for the message.
    :param minimum: smallest allowed value, if any.
    :param limit: largest allowed magnitude (None: any finite value).
    :return: the value as float.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ConfigError(f'{where}: must be a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(f'{where}: must be finite, got {value!r}')
    if minimum is not None and value < minimum:
        raise ConfigError(f'{where}: must be >= {minimum}, got {value!r}')
    if limit is not None and abs(value) > limit:
        text = f'{limit:.0e}'.replace('e+0', 'e').replace('e+', 'e')
        raise ConfigError(f'{where}: must be at most {text} in magnitude (SI units; larger '
                          f'values overflow the dynamics), got {value!r}')
    return value


def check_vector(value, where: str, length: int = 3) -> np.ndarray:
    """
    Return ``value`` as a float64 array of ``length`` finite numbers, or raise ConfigError.

    :param value: a list, tuple or 1-D array (integers are fine; a parameter file's arrays
        must not mix them with floats, which :mod:`inverse_dynamics.robot_files.params_file`
        checks).
    :param where: ``'<source>: <parameter>'`` for the message.
    :param length: the required number of elements.
    :return: a new array.
    """
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f'{where}: must be a list of {length} numbers, got {value!r}')
    if len(value) != length:
        raise ConfigError(f'{where}: must be a list of {length} numbers, got {len(value)}: '
                          f'{value!r}')
    return np.array([check_number(item, where) for item in value], dtype=float)


def check_gravity(value, where: str) -> np.ndarray:
    """
    Return a gravity vector [m/s^2] as a float64 array, or raise ConfigError.

    :param value: three numbers.
    :param where: ``'<source>: gravity'`` (or the option that gave it) for the message.
    :return: a new array.
    """
    return check_vector(value, where)


def check_inertia(inertia: np.ndarray, where: str) -> np.ndarray:
    """
    Return a symmetric 3x3 inertia tensor [kg m^2] if positive semi-definite, else raise.

    :param inertia: the tensor (symmetric by construction, see :func:`inertia_matrix`).
    :param where: ``'<source>: <joint>.inertia'`` for the message.
    :return: ``inertia``.
    """
    eigenvalues = np.linalg.eigvalsh(inertia)
    if eigenvalues.min() < -PSD_TOLERANCE * max(1.0, float(np.abs(inertia).max())):
        raise ConfigError(f'{where}: must be positive semi-definite, got eigenvalues '
                          f'{eigenvalues.round(12).tolist()}')
    return inertia


def check_joint_names(names, where: str) -> Tuple[str, ...]:
    """
    Return the joint names as a tuple if they are valid, unique ROS parameter names.

    :param names: the ``joints`` list.
    :param where: ``'<source>: joints'`` for the message.
    :return: the names.
    """
    if names is None:
        raise ConfigError(f'{where}: missing (required, the ordered list of joint names)')
    if isinstance(names, (str, bytes)) or not isinstance(names, (list, tuple)):
        raise ConfigError(f'{where}: must be a list of joint names, got {names!r}')
    if not names:
        raise ConfigError(f'{where}: must list at least one joint, got []')
    for name in names:
        if not isinstance(name, str) or not JOINT_NAME_PATTERN.match(name):
            raise ConfigError(
                f'{where}: joint names must be letters, digits and underscores, starting with '
                f'a letter (they are ROS parameter names), got {name!r}')
        if name in RESERVED_NAMES:
            raise ConfigError(f'{where}: {name!r} is a reserved parameter name')
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise ConfigError(f'{where}: duplicate joint names: {", ".join(duplicates)}')
    return tuple(names)


# The model ------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Joint:
    """One joint and the link it carries; arrays are read-only float64."""

    name: str
    joint_type: str
    axis: np.ndarray
    origin_xyz: np.ndarray
    origin_rpy: np.ndarray
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    effort_limit: float = math.inf
    armature: float = 0.0
    viscous_friction: float = 0.0
    coulomb_friction: float = 0.0
    smoothing_velocity: float = DEFAULT_SMOOTHING_VELOCITY
    collision_threshold: float = 0.0

    @property
    def is_prismatic(self) -> bool:
        """Return whether the joint translates along its axis."""
        return self.joint_type == 'prismatic'


@dataclass(frozen=True, eq=False)
class Frame:
    """A frame fixed to a link: the joint that moves it (-1: the base) and its pose there."""

    joint: int
    rotation: np.ndarray  # frame axes in the joint frame (3x3)
    translation: np.ndarray  # frame origin in the joint frame [m]


@dataclass(frozen=True, eq=False)
class Payload:
    """A rigid body fixed to a joint's link: mass [kg], CoM [m], inertia [kg m^2] there."""

    mass: float
    com: np.ndarray  # in the frame of ``joint``
    inertia: np.ndarray  # about the CoM, in the frame of ``joint``
    joint: int  # the index of the joint whose link carries it
    frame: str  # the frame it was given in (a joint's, or a URDF link's)

    @property
    def is_empty(self) -> bool:
        """Return whether there is no payload (zero mass)."""
        return self.mass == 0.0


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A validated serial chain, built by :func:`model_from_parameters` or a loader."""

    joints: Tuple[Joint, ...]
    gravity: np.ndarray
    source: str = '<parameters>'
    payload: Optional[Payload] = None
    # Declared (and checked): every revolute axis parallel to one base direction.
    planar_inertias: bool = False
    # Named frames fixed to links: every joint's, 'base', and a URDF's links.
    frames: Mapping[str, Frame] = field(default_factory=dict, repr=False)

    @property
    def dof(self) -> int:
        """Return the number of joints."""
        return len(self.joints)

    @property
    def joint_names(self) -> Tuple[str, ...]:
        """Return the joint names in model order (the order of every vector and matrix)."""
        return tuple(joint.name for joint in self.joints)

    @property
    def effort_limits(self) -> np.ndarray:
        """Return the per-joint effort limits [N m or N]; ``inf`` where none is set."""
        return np.array([joint.effort_limit for joint in self.joints])

    @property
    def collision_thresholds(self) -> np.ndarray:
        """Return the per-joint collision thresholds [N m or N]; 0 where a joint never triggers."""
        return np.array([joint.collision_threshold for joint in self.joints])

    @property
    def revolute_mask(self) -> np.ndarray:
        """Return a boolean array, true for revolute joints."""
        return np.array([not joint.is_prismatic for joint in self.joints])


def rpy_to_matrix(rpy) -> np.ndarray:
    """
    Return the rotation matrix of URDF fixed-axis roll, pitch, yaw angles.

    :param rpy: (roll, pitch, yaw) [rad].
    :return: R = Rz(yaw) Ry(pitch) Rx(roll), a 3x3 array.
    """
    roll, pitch, yaw = (float(angle) for angle in rpy)
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def inertia_matrix(ixx, ixy, ixz, iyy, iyz, izz) -> np.ndarray:
    """Return the symmetric 3x3 inertia tensor of its six independent entries [kg m^2]."""
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def inertia_entries(inertia: np.ndarray) -> Dict[str, float]:
    """Return the six independent entries of an inertia tensor by their INERTIA_KEYS names."""
    return {key: float(inertia[row, col])
            for key, (row, col) in zip(INERTIA_KEYS, _INERTIA_INDICES)}


def combine_bodies(bodies):
    """
    Return one body equivalent to rigid bodies joined in one frame (parallel-axis theorem).

    Masses add, the centre of mass is the mass-weighted mean, and each inertia moves to it:
    I + m (|d|^2 E - d d^T), d the offset from the common centre of mass.

    :param bodies: (mass [kg], com [m], inertia about the com [kg m^2]) tuples, one frame.
    :return: (mass, com, inertia) of the whole; massless parts add their inertia only.
    """
    bodies = [(mass, np.asarray(com, float), np.asarray(inertia, float))
              for mass, com, inertia in bodies if mass != 0.0 or np.any(inertia)]
    if len(bodies) == 1:
        return bodies[0]
    total = sum(mass for mass, _, _ in bodies)
    if total == 0.0:
        return 0.0, np.zeros(3), sum((inertia for _, _, inertia in bodies), np.zeros((3, 3)))
    centre = sum((mass * com for mass, com, _ in bodies), np.zeros(3)) / total
    inertia = np.zeros((3, 3))
    for mass, com, part in bodies:
        offset = com - centre
        inertia += part + mass * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    return total, centre, (inertia + inertia.T) / 2.0


def _frozen(values) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.flags.writeable = False
    return array


def flatten_parameters(tree: Mapping[str, Any], prefix: str = '',
                       keep_empty: bool = False) -> Dict[str, Any]:
    """
    Return nested parameter maps as dotted names, the way ROS 2 reads a parameter file.

    Flat input comes back unchanged, so either form may be passed.

    :param tree: nested dictionaries (the content of ``ros__parameters``).
    :param prefix: name prefix for the recursion.
    :param keep_empty: keep an empty map as a value (``{}``) instead of dropping it, so that
        a file's checks can name it.
    :return: a flat dictionary.
    """
    flat = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping) and (value or not keep_empty):
            flat.update(flatten_parameters(value, name + '.', keep_empty))
        else:
            flat[name] = value
    return flat


def _inertia_of(inertia, where) -> np.ndarray:
    """Return a checked inertia tensor of a mapping of INERTIA_KEYS, an array or None (zero)."""
    if inertia is None or isinstance(inertia, Mapping):
        entries = inertia or {}
        inertia = inertia_matrix(*(check_number(entries.get(key, 0.0), f'{where}.{key}')
                                   for key in INERTIA_KEYS))
    else:
        inertia = np.array(inertia, dtype=float)
        for key, value in inertia_entries(inertia).items():
            check_number(value, f'{where}.{key}')
    return check_inertia(inertia, where)


def _check_body(mass, inertia, where: str):
    """Return a checked (mass, inertia) of a rigid body; ``where`` names it (no dot)."""
    mass = check_number(mass, f'{where}.mass')
    if mass < 0.0:
        raise ConfigError(f'{where}.mass: must be >= 0 (0 for a massless link), got {mass!r}')
    inertia = _inertia_of(inertia, f'{where}.inertia')
    if mass == 0.0 and np.any(inertia):
        raise ConfigError(f'{where}.inertia: must be zero for a massless link (mass 0), got '
                          f'{list(inertia_entries(inertia).values())}')
    return mass, inertia


def _non_negative(value, where: str) -> float:
    value = check_number(value, where)
    if value < 0.0:
        raise ConfigError(f'{where}: must be >= 0, got {value!r}')
    return value


def make_joint(name: str, joint_type, axis, mass, origin_xyz=(0.0, 0.0, 0.0),
               origin_rpy=(0.0, 0.0, 0.0), com=(0.0, 0.0, 0.0), inertia=None,
               effort_limit=math.inf, armature=0.0, viscous_friction=0.0,
               coulomb_friction=0.0, smoothing_velocity=DEFAULT_SMOOTHING_VELOCITY,
               collision_threshold=0.0, source: str = '<values>') -> Joint:
    """
    Return a validated :class:`Joint` of raw values (numbers, lists or arrays).

    :param name: the joint name (checked with the others by :func:`make_model`).
    :param joint_type: ``revolute`` or ``prismatic``.
    :param axis: joint axis in the joint frame (normalized here; zero is an error).
    :param mass: link mass [kg], >= 0 (0: a massless link, whose inertia must be 0).
    :param origin_xyz: joint origin in the previous joint's frame [m].
    :param origin_rpy: its roll, pitch, yaw [rad].
    :param com: link centre of mass in the joint frame [m].
    :param inertia: a mapping of :data:`INERTIA_KEYS` (missing ones 0) or a symmetric 3x3
        array [kg m^2], about the centre of mass in the joint frame (None: zero).
    :param effort_limit: [N m | N], > 0 (inf: none).
    :param armature: reflected rotor inertia [kg m^2 | kg], >= 0.
    :param viscous_friction: [N m s/rad | N s/m], >= 0.
    :param coulomb_friction: [N m | N], >= 0.
    :param smoothing_velocity: [rad/s | m/s], > 0: the scale of the Coulomb term's tanh.
    :param collision_threshold: [N m | N], >= 0: the external effort beyond which the
        external-torque observer reports a collision (0: never).
    :param source: what to call the values in error messages (a file name).
    :return: the joint, with read-only arrays.
    :raises ConfigError: naming ``<source>: <name>.<key>``.
    """
    def where(key: str) -> str:
        return f'{source}: {name}.{key}'

    if joint_type not in JOINT_TYPES:
        raise ConfigError(f'{where("type")}: must be one of {", ".join(JOINT_TYPES)}, '
                          f'got {joint_type!r}')
    axis = check_vector(axis, where('axis'))
    norm = float(np.linalg.norm(axis))
    if norm < 1e-12:
        raise ConfigError(f'{where("axis")}: must be a non-zero vector, got {axis.tolist()}')
    mass, inertia = _check_body(mass, inertia, f'{source}: {name}')
    smoothing_velocity = check_number(smoothing_velocity, where('friction.smoothing_velocity'))
    if smoothing_velocity <= 0.0:
        raise ConfigError(f'{where("friction.smoothing_velocity")}: must be > 0, got '
                          f'{smoothing_velocity!r}')
    effort_limit = check_number(effort_limit, where('effort_limit'), limit=None) \
        if effort_limit != math.inf else math.inf
    if effort_limit <= 0.0:
        raise ConfigError(f'{where("effort_limit")}: must be > 0, got {effort_limit!r}')
    return Joint(
        name=name,
        joint_type=joint_type,
        axis=_frozen(axis / norm),
        origin_xyz=_frozen(check_vector(origin_xyz, where('origin_xyz'))),
        origin_rpy=_frozen(check_vector(origin_rpy, where('origin_rpy'))),
        mass=mass,
        com=_frozen(check_vector(com, where('com'))),
        inertia=_frozen(inertia),
        effort_limit=effort_limit,
        armature=_non_negative(armature, where('armature')),
        viscous_friction=_non_negative(viscous_friction, where('friction.viscous')),
        coulomb_friction=_non_negative(coulomb_friction, where('friction.coulomb')),
        smoothing_velocity=smoothing_velocity,
        collision_threshold=_non_negative(collision_threshold, where('collision_threshold')),
    )


_IDENTITY = _frozen(np.eye(3))
_ORIGIN = _frozen(np.zeros(3))


def make_model(joints, gravity=DEFAULT_GRAVITY, source: str = '<values>',
               frames: Optional[Mapping[str, Frame]] = None,
               planar_inertias: bool = False) -> RobotModel:
    """
    Return a validated :class:`RobotModel` of joints made by :func:`make_joint`.

    :param joints: the joints, base to tip.
    :param gravity: gravity in the base frame [m/s^2].
    :param source: what to call the values in error messages.
    :param frames: further named frames (a URDF's links); every joint's own frame and
        ``base`` are always there.
    :param planar_inertias: declare that every revolute axis is parallel to one base
        direction, so that only each link's inertia about it acts (see :func:`model_notes`;
        :func:`model_warnings` says when the axes contradict it).
    :return: the model, without a payload (see :func:`with_payload`).
    :raises ConfigError: for invalid or duplicate joint names, a bad gravity vector, or a
        ``planar_inertias`` that is not a bool.
    """
    check_joint_names([joint.name for joint in joints], f'{source}: joints')
    if not isinstance(planar_inertias, (bool, np.bool_)):
        raise ConfigError(f'{source}: planar_inertias: must be true or false, got '
                          f'{planar_inertias!r}')
    named = dict(frames or {})
    named.setdefault(BASE_FRAME, Frame(-1, _IDENTITY, _ORIGIN))
    named.update((joint.name, Frame(index, _IDENTITY, _ORIGIN))
                 for index, joint in enumerate(joints))
    return RobotModel(joints=tuple(joints), gravity=_frozen(check_gravity(
        gravity, f'{source}: gravity')), source=source, frames=named,
        planar_inertias=bool(planar_inertias))


def revolute_axes_in_base(joints) -> np.ndarray:
    """
    Return the unit axes of the revolute joints in base axes at q = 0, shape (revolute, 3).

    The frames' rotations at q = 0 are the products of the origins' roll-pitch-yaw rotations.
    When all these axes are parallel they stay so at every q (a rotation about an axis keeps
    the axes parallel to it), so the motion is planar: every link turns about that direction.
    """
    rotation = np.eye(3)
    axes = []
    for joint in joints:
        rotation = rotation @ rpy_to_matrix(joint.origin_rpy)
        if not joint.is_prismatic:
            axes.append(rotation @ joint.axis)
    return np.array(axes).reshape(-1, 3)


def _planar_contradiction(joints) -> Optional[str]:
    """Return why the revolute axes are not all parallel (None when they are)."""
    axes = revolute_axes_in_base(joints)
    names = [joint.name for joint in joints if not joint.is_prismatic]
    for name, axis in zip(names[1:], axes[1:]):
        if np.linalg.norm(np.cross(axes[0], axis)) > 1e-9:
            return (f'the axis of {name} {np.round(axis, 6).tolist()} is not parallel to that '
                    f'of {names[0]} {np.round(axes[0], 6).tolist()} (base axes, q = 0)')
    return None


def make_payload(model: RobotModel, mass=0.0, com=(0.0, 0.0, 0.0), inertia=None,
                 frame: str = '', source: str = '<values>') -> Payload:
    """
    Return a validated :class:`Payload` for ``model``, expressed in its joint's frame.

    :param model: the robot that carries it.
    :param mass: [kg], >= 0 (0: no payload).
    :param com: its centre of mass in ``frame`` [m].
    :param inertia: about its centre of mass, in ``frame`` [kg m^2] (see :func:`make_joint`).
    :param frame: a joint (empty: the last one), or another frame of the model fixed to a
        joint's link (a URDF link folded into it); not the base.
    :param source: what to call the values in error messages.
    :return: the payload.
    :raises ConfigError: naming ``<source>: payload.<key>``.
    """
    mass, inertia = _check_body(mass, inertia, f'{source}: payload')
    com = check_vector(com, f'{source}: payload.com')
    if not isinstance(frame, str):
        raise ConfigError(f'{source}: payload.joint: must be a string, got {frame!r}')
    name = frame or model.joint_names[-1]
    found = model.frames.get(name)
    if found is None or found.joint < 0:
        known = [key for key, value in model.frames.items() if value.joint >= 0]
        raise ConfigError(f'{source}: payload.joint: {name!r} is not a joint or link of the '
                          f'chain (one of {", ".join(known)})')
    rotation = found.rotation
    return Payload(mass=mass, com=_frozen(rotation @ com + found.translation),
                   inertia=_frozen(rotation @ inertia @ rotation.T), joint=found.joint,
                   frame=name)


def with_payload(model: RobotModel, payload: Optional[Payload]) -> RobotModel:
    """Return ``model`` carrying ``payload`` instead of its own (None or empty: none)."""
    return replace(model, payload=None if payload is None or payload.is_empty else payload)


def with_collision_thresholds(model: RobotModel, thresholds) -> RobotModel:
    """
    Return ``model`` with these collision thresholds, one per joint [N m | N].

    :param model: the robot.
    :param thresholds: the thresholds, >= 0 (checked by the caller).
    :return: a new model (the rest unchanged).
    """
    joints = tuple(replace(joint, collision_threshold=float(value))
                   for joint, value in zip(model.joints, thresholds))
    return replace(model, joints=joints)


def model_from_parameters(parameters: Mapping[str, Any], source: str = '<parameters>'):
    """
    Build and validate a robot model from its parameters.

    :param parameters: ``joints``, ``gravity`` and one map per joint (``type``, ``axis``,
        ``inertia: {izz: ...}``, ...), nested as in a robot file or flat with dotted names
        (``joint2.inertia.izz``); the output of :func:`model_to_parameters` in either form.
        Every key must be a model parameter: node options are not (see
        :func:`inverse_dynamics.robot_files.params_file.model_parameters`).
    :param source: what to call the parameters in error messages (usually a file name).
    :return: a :class:`RobotModel`.
    :raises ConfigError: naming the source and the parameter, with expected and actual value.
    """
    flat = flatten_parameters(parameters)
    names = check_joint_names(flat.get('joints'), f'{source}: joints')
    known = {key.name for key in TOP_LEVEL_KEYS + PAYLOAD_KEYS}
    for name in names:
        known.update(f'{name}.{key}' for key in _JOINT_KEY_NAMES)
    for key in sorted(flat):
        if key not in known:
            check_not_below(key, known, source)
            expected = _map_expected(key, names)
            if expected:
                raise ConfigError(f'{source}: {key}: must be a map of {expected}, got '
                                  f'{flat[key]!r}')
            if key.split('.', 1)[0] in names:
                raise ConfigError(f'{source}: {key}: unknown parameter; a joint takes '
                                  f'{", ".join(_PLAIN_JOINT_KEY_NAMES)} and '
                                  f'inertia.{{{",".join(INERTIA_KEYS)}}}')
            if key.startswith('payload.'):
                raise ConfigError(f'{source}: {key}: unknown parameter; the payload takes '
                                  'mass, com, joint and inertia.'
                                  f'{{{",".join(INERTIA_KEYS)}}}')
            raise ConfigError(f'{source}: {key}: unknown parameter (not a joint listed in '
                              f'joints: {", ".join(names)})')
    joints = []
    for name in names:
        values = {}
        for key in JOINT_KEYS:
            dotted = f'{name}.{key.name}'
            if dotted in flat:
                values[_ARGUMENTS.get(key.name, key.name)] = flat[dotted]
            elif key.default is None:
                raise ConfigError(f'{source}: {dotted}: missing (required)')
        inertia = {key: values.pop(f'inertia.{key}') for key in INERTIA_KEYS
                   if f'inertia.{key}' in values}
        joints.append(make_joint(name, inertia=inertia, source=source,
                                 joint_type=values.pop('type'), **values))
    model = make_model(joints, flat.get('gravity', DEFAULT_GRAVITY), source,
                       planar_inertias=flat.get('planar_inertias', False))
    return with_payload(model, payload_from_parameters(model, flat, source))


def check_not_below(key: str, names, source: str) -> None:
    """
    Raise ConfigError if ``key`` lies below a parameter of ``names`` (a map put for a value).

    :param key: a flat parameter name that is not one of ``names``.
    :param names: the known parameter names.
    :param source: what to call the parameters in error messages.
    """
    parts = key.split('.')
    for end in range(1, len(parts)):
        head = '.'.join(parts[:end])
        if head in names:
            raise ConfigError(f'{source}: {head}: must be a single value, not a map (got '
                              f'{key})')


def _map_expected(key: str, names) -> str:
    """Return what the map is that a value stands in for (``shoulder: 5``), or ''."""
    head, _, rest = key.partition('.')
    if head == 'payload':
        return {'': 'mass, com, joint and inertia',
                'inertia': ', '.join(INERTIA_KEYS) + ' [kg m^2]'}.get(rest, '')
    if head not in names:
        return ''
    plain = sorted({name.split('.', 1)[0] for name in _JOINT_KEY_NAMES}, key=[
        name.split('.', 1)[0] for name in _JOINT_KEY_NAMES].index)
    return {'': f"the joint's parameters ({', '.join(plain)})",
            'inertia': ', '.join(INERTIA_KEYS) + ' [kg m^2]',
            'friction': 'viscous, coulomb and smoothing_velocity'}.get(rest, '')


# Joint keys whose make_joint argument has another name.
_ARGUMENTS = {'friction.viscous': 'viscous_friction', 'friction.coulomb': 'coulomb_friction',
              'friction.smoothing_velocity': 'smoothing_velocity'}


def payload_from_parameters(model: RobotModel, parameters: Mapping[str, Any],
                            source: str = '<parameters>') -> Payload:
    """
    Return the payload that the ``payload.*`` parameters give ``model`` (see PAYLOAD_KEYS).

    :param model: the robot that carries it (its frames name ``payload.joint``).
    :param parameters: flat parameters; missing payload keys take their defaults.
    :param source: what to call them in error messages.
    :return: the payload (mass 0 when none is given).
    :raises ConfigError: naming ``<source>: payload.<key>``.
    """
    return make_payload(
        model, mass=parameters.get('payload.mass', 0.0),
        com=parameters.get('payload.com', (0.0, 0.0, 0.0)),
        inertia={key: parameters[f'payload.inertia.{key}'] for key in INERTIA_KEYS
                 if f'payload.inertia.{key}' in parameters},
        frame=parameters.get('payload.joint', ''), source=source)


def model_to_parameters(model: RobotModel) -> Dict[str, Any]:
    """
    Return the nested parameters that describe ``model`` (full precision).

    :func:`model_from_parameters` reads them back to an equal model.

    :param model: the model.
    :return: nested dictionaries of plain Python values (the ``ros__parameters`` content),
        ready for ``yaml.safe_dump`` or
        :func:`inverse_dynamics.robot_files.params_file.format_parameter_file`.
    """
    tree = {'joints': list(model.joint_names), 'gravity': model.gravity.tolist()}
    if model.planar_inertias:
        tree['planar_inertias'] = True
    for joint in model.joints:
        entry = {
            'type': joint.joint_type,
            'axis': joint.axis.tolist(),
            'origin_xyz': joint.origin_xyz.tolist(),
            'origin_rpy': joint.origin_rpy.tolist(),
            'mass': joint.mass,
            'com': joint.com.tolist(),
            'inertia': inertia_entries(joint.inertia),
        }
        if math.isfinite(joint.effort_limit):
            entry['effort_limit'] = joint.effort_limit
        if joint.armature:
            entry['armature'] = joint.armature
        if (joint.viscous_friction or joint.coulomb_friction
                or joint.smoothing_velocity != DEFAULT_SMOOTHING_VELOCITY):
            entry['friction'] = {'viscous': joint.viscous_friction,
                                 'coulomb': joint.coulomb_friction,
                                 'smoothing_velocity': joint.smoothing_velocity}
        if joint.collision_threshold:
            entry['collision_threshold'] = joint.collision_threshold
        tree[joint.name] = entry
    payload = model.payload
    if payload is not None:
        # In its joint's frame, where the model keeps it.
        tree['payload'] = {'mass': payload.mass, 'com': payload.com.tolist(),
                           'inertia': inertia_entries(payload.inertia),
                           'joint': model.joint_names[payload.joint]}
    return tree


def _triangle_violations(model: RobotModel):
    """Return the joints whose link inertia's principal moments violate a + b >= c."""
    doubtful = []
    for joint in model.joints:
        moments = np.sort(np.linalg.eigvalsh(joint.inertia))
        if moments[0] + moments[1] < moments[2] * (1.0 - 1e-9):
            doubtful.append(joint.name)
    return doubtful


def model_warnings(model: RobotModel):
    """
    Return human-readable warnings about a valid but physically doubtful model.

    An inertia tensor whose principal moments violate the triangle inequality (a + b >= c)
    cannot belong to a real body. Such tensors (Izz only) are exact for a robot whose links all
    turn about parallel axes, so this is a warning, not an error; a robot file that declares
    ``planar_inertias: true`` gets a note instead (:func:`model_notes`), as long as its axes
    bear the declaration out (else that is a warning too).

    :param model: the model to inspect.
    :return: a list of strings, empty when nothing is doubtful.
    """
    warnings = []
    contradiction = _planar_contradiction(model.joints) if model.planar_inertias else None
    if contradiction is not None:
        warnings.append(f'{model.source}: planar_inertias: true, but {contradiction}: the '
                        'links do not all turn about one direction, so the declaration does '
                        'not hold')
    doubtful = _triangle_violations(model)
    if doubtful and (not model.planar_inertias or contradiction is not None):
        warnings.append(
            f'{model.source}: inertia of {", ".join(doubtful)}: principal moments violate the '
            'triangle inequality, so no rigid body has them (exact only for rotation about '
            'one principal axis; a robot whose revolute axes are all parallel can declare '
            'planar_inertias: true)')
    return warnings


def model_notes(model: RobotModel):
    """
    Return informational notes about a model: what its ``planar_inertias`` declaration means.

    :param model: the model to inspect.
    :return: a list of strings (the node logs them at INFO), empty when there is nothing to say.
    """
    doubtful = _triangle_violations(model)
    if not (doubtful and model.planar_inertias) or _planar_contradiction(model.joints):
        return []
    axes = revolute_axes_in_base(model.joints)
    direction = np.round(axes[0], 6).tolist() if len(axes) else 'none'
    return [f'{model.source}: planar_inertias: every revolute axis is parallel to {direction} '
            f'(base axes), so only the inertia about it acts; the inertias of '
            f'{", ".join(doubtful)} are not those of rigid bodies, as declared']
