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
Robot model: a serial chain of revolute and prismatic joints, loaded and validated once.

Conventions (URDF, REP 103, SI units: m, rad, kg, kg m^2, m/s^2, N, N m):

- Joint ``i`` has an origin (``origin_xyz`` [m], ``origin_rpy`` [rad], fixed-axis roll-pitch-yaw,
  R = Rz(yaw) Ry(pitch) Rx(roll)) relative to the frame of joint ``i - 1`` (the base frame for
  the first joint) at q = 0, and a unit ``axis`` in its own frame.
- Joint ``i`` carries its child link: ``mass`` [kg], centre of mass ``com`` [m] in the joint
  frame, and the inertia tensor about the centre of mass in the joint frame [kg m^2].
- ``gravity`` [m/s^2] is given in the base frame.

The parameters arrive as the flat, dotted names that a ROS 2 node sees (``joint1.mass``,
``joint1.inertia.izz``): :func:`load_parameters_file` flattens a parameter YAML file into exactly
that form, so the node and the command-line tools share :func:`model_from_parameters`.
"""

from dataclasses import dataclass, field
import math
import os
import re
from typing import Any, Dict, Mapping, Optional, Tuple

from inverse_dynamics.options import NODE_OPTION_NAMES
import numpy as np
import yaml

NODE_NAME = 'inverse_dynamics'
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
JOINT_TYPES = ('revolute', 'prismatic')
INERTIA_KEYS = ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')
JOINT_KEYS = ('type', 'axis', 'origin_xyz', 'origin_rpy', 'mass', 'com', 'effort_limit')
REQUIRED_JOINT_KEYS = ('type', 'axis', 'mass')
# Parameters that every ROS 2 node has or that rclpy adds; they are not part of the model.
ROS_PARAMETER_NAMES = frozenset({'use_sim_time', 'start_type_description_service'})
ROS_PARAMETER_PREFIXES = ('qos_overrides.',)
JOINT_NAME_PATTERN = re.compile(r'[A-Za-z][A-Za-z0-9_]*\Z')  # usable as a ROS parameter name
# Largest negative eigenvalue, relative to max(1, |largest entry|), that an inertia tensor may
# have: round-off below it is not a physical error.
PSD_TOLERANCE = 1e-12

# Column layout of RobotModel.packed, one row per joint, read by inverse_dynamics.dynamics.
PACK_ROTATION = slice(0, 9)      # origin rotation, row-major 3x3
PACK_TRANSLATION = slice(9, 12)  # origin translation [m]
PACK_AXIS = slice(12, 15)        # unit axis in the joint frame
PACK_PRISMATIC = 15              # 1.0 for prismatic joints, 0.0 for revolute
PACK_MASS = 16                   # [kg]
PACK_COM = slice(17, 20)         # [m]
PACK_INERTIA = slice(20, 29)     # about the CoM, row-major 3x3 [kg m^2]
PACK_WIDTH = 29


class ConfigError(ValueError):
    """A robot configuration that cannot be used; the message names the source and parameter."""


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
    """A validated serial chain, built by :func:`model_from_parameters` or :func:`load_model`."""

    joints: Tuple[Joint, ...]
    gravity: np.ndarray
    source: str = '<parameters>'
    packed: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        packed = np.zeros((len(self.joints), PACK_WIDTH))
        for row, joint in zip(packed, self.joints):
            row[PACK_ROTATION] = rpy_to_matrix(joint.origin_rpy).ravel()
            row[PACK_TRANSLATION] = joint.origin_xyz
            row[PACK_AXIS] = joint.axis
            row[PACK_PRISMATIC] = 1.0 if joint.is_prismatic else 0.0
            row[PACK_MASS] = joint.mass
            row[PACK_COM] = joint.com
            row[PACK_INERTIA] = joint.inertia.ravel()
        packed.flags.writeable = False
        object.__setattr__(self, 'packed', packed)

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


def _frozen(values) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.flags.writeable = False
    return array


class _Reader:
    """Typed access to flat parameters, raising ConfigError that names source and parameter."""

    def __init__(self, parameters: Mapping[str, Any], source: str):
        self.parameters = parameters
        self.source = source

    def error(self, name: str, message: str) -> ConfigError:
        return ConfigError(f'{self.source}: {name}: {message}')

    def number(self, name: str, value) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(name, f'must be a number, got {value!r}')
        value = float(value)
        if not math.isfinite(value):
            raise self.error(name, f'must be finite, got {value!r}')
        return value

    def get_number(self, name: str, default: Optional[float] = None) -> float:
        if name not in self.parameters:
            if default is None:
                raise self.error(name, 'missing (required)')
            return default
        return self.number(name, self.parameters[name])

    def get_vector(self, name: str, default=None, length: int = 3) -> np.ndarray:
        if name not in self.parameters:
            if default is None:
                raise self.error(name, f'missing (required, a list of {length} numbers)')
            return np.array(default, dtype=float)
        value = self.parameters[name]
        if isinstance(value, np.ndarray):
            value = value.tolist()
        if not isinstance(value, (list, tuple)):
            raise self.error(name, f'must be a list of {length} numbers, got {value!r}')
        if len(value) != length:
            raise self.error(
                name, f'must be a list of {length} numbers, got {len(value)}: {value!r}')
        numbers = [self.number(name, item) for item in value]
        kinds = {type(item) for item in value}
        if kinds == {int, float}:
            # ROS 2 parameter arrays are homogeneous: rcl rejects [0.0, 0, 1] in a params file.
            raise self.error(
                name, f'mixes integers and floats, which a ROS 2 parameter cannot hold; '
                f'write every element as a float (e.g. 0.0), got {value!r}')
        return np.array(numbers, dtype=float)

    def get_string(self, name: str, choices: Tuple[str, ...]) -> str:
        if name not in self.parameters:
            raise self.error(name, f'missing (required, one of {", ".join(choices)})')
        value = self.parameters[name]
        if value not in choices:
            raise self.error(name, f'must be one of {", ".join(choices)}, got {value!r}')
        return value


def _is_ros_parameter(name: str) -> bool:
    return (name in ROS_PARAMETER_NAMES or name in NODE_OPTION_NAMES
            or name.startswith(ROS_PARAMETER_PREFIXES))


def model_parameter_names(parameters: Mapping[str, Any]):
    """
    Return the names in ``parameters`` that describe the model (not node options or ROS's own).

    :param parameters: flat parameter names and values.
    :return: a sorted list of names.
    """
    return sorted(name for name in parameters if not _is_ros_parameter(name))


def model_from_parameters(parameters: Mapping[str, Any], source: str = '<parameters>'):
    """
    Build and validate a robot model from flat ROS 2 parameters.

    :param parameters: dotted names to values, as a node sees them (``joints``, ``gravity``,
        ``<joint>.type``, ``<joint>.inertia.izz``, ...); node options and ROS's own parameters
        are ignored.
    :param source: what to call the parameters in error messages (usually a file name).
    :return: a :class:`RobotModel`.
    :raises ConfigError: naming the source and the parameter, with expected and actual value.
    """
    reader = _Reader(parameters, source)
    names = parameters.get('joints')
    if names is None:
        raise reader.error('joints', 'missing (required, the ordered list of joint names)')
    if isinstance(names, (str, bytes)) or not isinstance(names, (list, tuple)):
        raise reader.error('joints', f'must be a list of joint names, got {names!r}')
    if not names:
        raise reader.error('joints', 'must list at least one joint, got []')
    reserved = ({'joints', 'gravity'} | NODE_OPTION_NAMES | ROS_PARAMETER_NAMES
                | {prefix.rstrip('.') for prefix in ROS_PARAMETER_PREFIXES})
    for name in names:
        if not isinstance(name, str) or not JOINT_NAME_PATTERN.match(name):
            raise reader.error(
                'joints', f'joint names must be letters, digits and underscores, starting with '
                f'a letter (they are ROS parameter names), got {name!r}')
        if name in reserved:
            raise reader.error('joints', f'{name!r} is a reserved parameter name')
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise reader.error('joints', f'duplicate joint names: {", ".join(duplicates)}')

    known = {'joints', 'gravity'}
    for name in names:
        known.update(f'{name}.{key}' for key in JOINT_KEYS)
        known.update(f'{name}.inertia.{key}' for key in INERTIA_KEYS)
    for key in model_parameter_names(parameters):
        if key not in known:
            head = key.split('.', 1)[0]
            if head in names:
                raise reader.error(key, f'unknown parameter; a joint takes {", ".join(JOINT_KEYS)}'
                                        f' and inertia.{{{",".join(INERTIA_KEYS)}}}')
            raise reader.error(key, f'unknown parameter (not a joint listed in joints: '
                                    f'{", ".join(names)})')

    gravity = reader.get_vector('gravity', DEFAULT_GRAVITY)
    joints = tuple(_read_joint(reader, name) for name in names)
    return RobotModel(joints=joints, gravity=_frozen(gravity), source=source)


def _read_joint(reader: _Reader, name: str) -> Joint:
    for key in REQUIRED_JOINT_KEYS:
        if f'{name}.{key}' not in reader.parameters:
            raise reader.error(f'{name}.{key}', 'missing (required)')
    joint_type = reader.get_string(f'{name}.type', JOINT_TYPES)
    axis = reader.get_vector(f'{name}.axis')
    norm = float(np.linalg.norm(axis))
    if norm < 1e-12:
        raise reader.error(f'{name}.axis', f'must be a non-zero vector, got {axis.tolist()}')
    mass = reader.get_number(f'{name}.mass')
    if mass < 0.0:
        raise reader.error(f'{name}.mass', f'must be >= 0 (0 for a massless link), got {mass!r}')
    inertia = inertia_matrix(*(reader.get_number(f'{name}.inertia.{key}', 0.0)
                               for key in INERTIA_KEYS))
    scale = max(1.0, float(np.abs(inertia).max()))
    if np.linalg.eigvalsh(inertia).min() < -PSD_TOLERANCE * scale:
        raise reader.error(
            f'{name}.inertia', f'must be positive semi-definite, got eigenvalues '
            f'{np.linalg.eigvalsh(inertia).round(12).tolist()}')
    if mass == 0.0 and np.any(inertia):
        raise reader.error(
            f'{name}.inertia', 'must be zero for a massless link (mass 0), got '
            f'{[float(value) for value in inertia[np.triu_indices(3)]]}')
    effort_limit = reader.get_number(f'{name}.effort_limit', math.inf)
    if effort_limit <= 0.0:
        raise reader.error(f'{name}.effort_limit', f'must be > 0, got {effort_limit!r}')
    return Joint(
        name=name,
        joint_type=joint_type,
        axis=_frozen(axis / norm),
        origin_xyz=_frozen(reader.get_vector(f'{name}.origin_xyz', (0.0, 0.0, 0.0))),
        origin_rpy=_frozen(reader.get_vector(f'{name}.origin_rpy', (0.0, 0.0, 0.0))),
        mass=mass,
        com=_frozen(reader.get_vector(f'{name}.com', (0.0, 0.0, 0.0))),
        inertia=_frozen(inertia),
        effort_limit=effort_limit,
    )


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


def flatten_parameters(tree: Mapping[str, Any], prefix: str = '') -> Dict[str, Any]:
    """
    Return nested parameter maps as dotted names, the way ROS 2 reads a parameter file.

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


def _matches_node(key: str, node_name: str) -> bool:
    return key in ('/**', node_name, '/' + node_name) or (
        key.startswith('/') and key.rsplit('/', 1)[-1] == node_name)


def load_parameters_file(path, node_name: str = NODE_NAME) -> Dict[str, Any]:
    """
    Read the node's flat parameters from a ROS 2 parameter YAML file.

    Entries for ``/**``, ``inverse_dynamics``, ``/inverse_dynamics`` or ``/<namespace>/
    inverse_dynamics`` apply, in file order (later ones win); other nodes' entries are skipped.

    :param path: the file.
    :param node_name: the node whose parameters to read.
    :return: dotted parameter names to values.
    :raises ConfigError: if the file cannot be read or has no entry for the node.
    """
    name = os.fspath(path)
    try:
        with open(name, encoding='utf-8') as stream:
            document = yaml.safe_load(stream)
    except OSError as error:
        raise ConfigError(f'{name}: cannot read: {error.strerror}') from error
    except yaml.YAMLError as error:
        raise ConfigError(f'{name}: not valid YAML: {error}'.replace('\n', ' ')) from error
    if not isinstance(document, dict):
        raise ConfigError(f'{name}: must be a ROS 2 parameter file (a map of node names), '
                          f'got {type(document).__name__}')
    flat = {}
    for key, entry in document.items():
        if not _matches_node(str(key), node_name):
            continue
        if not isinstance(entry, dict) or set(entry) != {'ros__parameters'}:
            raise ConfigError(f'{name}: {key}: must hold exactly one key, ros__parameters')
        parameters = entry['ros__parameters']
        if not isinstance(parameters, dict):
            raise ConfigError(f'{name}: {key}.ros__parameters: must be a map, '
                              f'got {parameters!r}')
        flat.update(flatten_parameters(parameters))
    if not flat:
        raise ConfigError(f'{name}: no parameters for node {node_name!r} (expected a top-level '
                          f'key {node_name!r} or "/**" holding ros__parameters)')
    return flat


def load_model(path, node_name: str = NODE_NAME) -> RobotModel:
    """
    Load and validate the robot model of a ROS 2 parameter YAML file.

    :param path: the file.
    :param node_name: the node whose parameters to read.
    :return: a :class:`RobotModel`.
    :raises ConfigError: naming the file and the parameter.
    """
    return model_from_parameters(load_parameters_file(path, node_name),
                                 source=os.fspath(path))


def model_to_parameters(model: RobotModel) -> Dict[str, Any]:
    """
    Return the nested ``ros__parameters`` content that describes ``model`` (full precision).

    :param model: the model.
    :return: nested dictionaries of plain Python values, ready for ``yaml.safe_dump``.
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
            'inertia': {key: float(joint.inertia[row, col]) for key, (row, col) in zip(
                INERTIA_KEYS, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))},
        }
        if math.isfinite(joint.effort_limit):
            entry['effort_limit'] = joint.effort_limit
        tree[joint.name] = entry
    return tree
