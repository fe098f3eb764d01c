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
- ``gravity`` [m/s^2] is given in the base frame.

A model is built from its parameters (:func:`model_from_parameters`): ``joints``, ``gravity``
and one map per joint, nested as in a robot file's ``ros__parameters`` or flat with dotted
names (``joint2.inertia.izz``) as a ROS 2 node sees them. The model knows nothing of parameter
files or node options (:mod:`inverse_dynamics.params_file` does). Every check of a value and
its message live here, in the ``check_*`` functions, which the URDF import, the node and the
command-line tools use too.
"""

from dataclasses import dataclass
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


@dataclass(frozen=True)
class ModelKey:
    """One parameter of the robot model: its name, default (None: required) and meaning."""

    name: str
    default: Any
    description: str


# The model's parameters: the top-level ones, and those of each joint (``<joint>.<name>``).
# The node declares and describes exactly these; the README's table lists them.
TOP_LEVEL_KEYS = (
    ModelKey('joints', None,
             'Ordered joint names of the serial chain, base to tip (the order of every output).'),
    ModelKey('gravity', list(DEFAULT_GRAVITY), 'Gravity vector [m/s^2] in the base frame.'),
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
)
_JOINT_KEY_NAMES = tuple(key.name for key in JOINT_KEYS)
_PLAIN_JOINT_KEY_NAMES = tuple(name for name in _JOINT_KEY_NAMES if '.' not in name)
RESERVED_NAMES = frozenset(key.name for key in TOP_LEVEL_KEYS)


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
        must not mix them with floats, which :mod:`inverse_dynamics.params_file` checks).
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

    @property
    def is_prismatic(self) -> bool:
        """Return whether the joint translates along its axis."""
        return self.joint_type == 'prismatic'


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A validated serial chain, built by :func:`model_from_parameters` or a loader."""

    joints: Tuple[Joint, ...]
    gravity: np.ndarray
    source: str = '<parameters>'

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


def _frozen(values) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.flags.writeable = False
    return array


def flatten_parameters(tree: Mapping[str, Any], prefix: str = '') -> Dict[str, Any]:
    """
    Return nested parameter maps as dotted names, the way ROS 2 reads a parameter file.

    Flat input comes back unchanged, so either form may be passed.

    :param tree: nested dictionaries (the content of ``ros__parameters``).
    :param prefix: name prefix for the recursion.
    :return: a flat dictionary.
    """
    flat = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            flat.update(flatten_parameters(value, name + '.'))
        else:
            flat[name] = value
    return flat


def make_joint(name: str, joint_type, axis, mass, origin_xyz=(0.0, 0.0, 0.0),
               origin_rpy=(0.0, 0.0, 0.0), com=(0.0, 0.0, 0.0), inertia=None,
               effort_limit=math.inf, source: str = '<values>') -> Joint:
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
    mass = check_number(mass, where('mass'))
    if mass < 0.0:
        raise ConfigError(f'{where("mass")}: must be >= 0 (0 for a massless link), got {mass!r}')
    if inertia is None or isinstance(inertia, Mapping):
        entries = inertia or {}
        inertia = inertia_matrix(*(check_number(entries.get(key, 0.0), where(f'inertia.{key}'))
                                   for key in INERTIA_KEYS))
    else:
        inertia = np.array(inertia, dtype=float)
        for key, value in inertia_entries(inertia).items():
            check_number(value, where(f'inertia.{key}'))
    check_inertia(inertia, where('inertia'))
    if mass == 0.0 and np.any(inertia):
        raise ConfigError(f'{where("inertia")}: must be zero for a massless link (mass 0), got '
                          f'{list(inertia_entries(inertia).values())}')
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
    )


def make_model(joints, gravity=DEFAULT_GRAVITY, source: str = '<values>') -> RobotModel:
    """
    Return a validated :class:`RobotModel` of joints made by :func:`make_joint`.

    :param joints: the joints, base to tip.
    :param gravity: gravity in the base frame [m/s^2].
    :param source: what to call the values in error messages.
    :return: the model.
    :raises ConfigError: for invalid or duplicate joint names or a bad gravity vector.
    """
    check_joint_names([joint.name for joint in joints], f'{source}: joints')
    return RobotModel(joints=tuple(joints), gravity=_frozen(check_gravity(
        gravity, f'{source}: gravity')), source=source)


def model_from_parameters(parameters: Mapping[str, Any], source: str = '<parameters>'):
    """
    Build and validate a robot model from its parameters.

    :param parameters: ``joints``, ``gravity`` and one map per joint (``type``, ``axis``,
        ``inertia: {izz: ...}``, ...), nested as in a robot file or flat with dotted names
        (``joint2.inertia.izz``); the output of :func:`model_to_parameters` in either form.
        Every key must be a model parameter: node options are not (see
        :func:`inverse_dynamics.params_file.model_parameters`).
    :param source: what to call the parameters in error messages (usually a file name).
    :return: a :class:`RobotModel`.
    :raises ConfigError: naming the source and the parameter, with expected and actual value.
    """
    flat = flatten_parameters(parameters)
    names = check_joint_names(flat.get('joints'), f'{source}: joints')
    known = set(RESERVED_NAMES)
    for name in names:
        known.update(f'{name}.{key}' for key in _JOINT_KEY_NAMES)
    for key in sorted(flat):
        if key not in known:
            if key.split('.', 1)[0] in names:
                raise ConfigError(f'{source}: {key}: unknown parameter; a joint takes '
                                  f'{", ".join(_PLAIN_JOINT_KEY_NAMES)} and '
                                  f'inertia.{{{",".join(INERTIA_KEYS)}}}')
            raise ConfigError(f'{source}: {key}: unknown parameter (not a joint listed in '
                              f'joints: {", ".join(names)})')
    joints = []
    for name in names:
        values = {}
        for key in JOINT_KEYS:
            dotted = f'{name}.{key.name}'
            if dotted in flat:
                values[key.name] = flat[dotted]
            elif key.default is None:
                raise ConfigError(f'{source}: {dotted}: missing (required)')
        inertia = {key: values.pop(f'inertia.{key}') for key in INERTIA_KEYS
                   if f'inertia.{key}' in values}
        joints.append(make_joint(name, inertia=inertia, source=source,
                                 joint_type=values.pop('type'), **values))
    return make_model(joints, flat.get('gravity', DEFAULT_GRAVITY), source)


def model_to_parameters(model: RobotModel) -> Dict[str, Any]:
    """
    Return the nested parameters that describe ``model`` (full precision).

    :func:`model_from_parameters` reads them back to an equal model.

    :param model: the model.
    :return: nested dictionaries of plain Python values (the ``ros__parameters`` content),
        ready for ``yaml.safe_dump`` or :func:`inverse_dynamics.params_file.format_parameter_file`.
    """
    tree = {'joints': list(model.joint_names), 'gravity': model.gravity.tolist()}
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
        tree[joint.name] = entry
    return tree


def model_warnings(model: RobotModel):
    """
    Return human-readable warnings about a valid but physically doubtful model.

    An inertia tensor whose principal moments violate the triangle inequality (a + b >= c)
    cannot belong to a real body. The seed robot's Izz-only links are such tensors, and they are
    exact for its motion about parallel axes, so this is a warning, not an error.

    :param model: the model to inspect.
    :return: a list of strings, empty when nothing is doubtful.
    """
    doubtful = []
    for joint in model.joints:
        moments = np.sort(np.linalg.eigvalsh(joint.inertia))
        if moments[0] + moments[1] < moments[2] * (1.0 - 1e-9):
            doubtful.append(joint.name)
    if not doubtful:
        return []
    return [f'{model.source}: inertia of {", ".join(doubtful)}: principal moments violate the '
            'triangle inequality, so no rigid body has them (exact only for rotation about '
            'one principal axis)']
