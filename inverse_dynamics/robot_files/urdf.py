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
URDF import: the serial chain between two links of a URDF robot, as this package's parameters.

URDF (http://wiki.ros.org/urdf/XML) puts each joint's frame at its child link's frame: the joint
``origin`` is the pose of that frame in the parent link's frame (fixed-axis roll-pitch-yaw, the
convention of :func:`inverse_dynamics.mathematics.model.rpy_to_matrix`), the ``axis`` is in the
joint frame, and a link's ``inertial/origin`` places its centre of mass and the axes of its inertia
tensor (about the centre of mass) in the link frame. Units: m, rad, kg, kg m^2, N m or N.

The conversion (the model of :mod:`inverse_dynamics.mathematics.model`: joint ``i``'s origin in
joint ``i - 1``'s frame at q = 0, link ``i``'s mass, CoM and inertia in joint ``i``'s frame):

- The chain is the path from the base link to the tip link; its movable joints (revolute,
  continuous as revolute, prismatic) become the model's joints, in order.
- Every other link is rigidly attached to the nearest chain joint above it: fixed joints keep
  their pose, movable joints off the chain (past the tip, or on side branches) are locked at
  q = 0 (a mimic joint at its offset), like a gripper that holds still. Their transforms fold
  into the next chain joint's origin, and their bodies merge into that joint's body: masses
  add, the CoM is the mass-weighted mean, and each inertia tensor is rotated into the joint
  frame (R I R^T) and moved to the common CoM by the parallel-axis theorem
  (I + m (|d|^2 E - d d^T)). Bodies above the first chain joint belong to the fixed base and
  drop out; links outside the base link's subtree are ignored.
- ``gravity`` is given in the base link's frame.

The XML is read with the standard library's ElementTree: the subset of URDF that dynamics need
(links, joints, inertials) is small, every element gets a specific error message this way, and
no dependency is added. ElementTree resolves no external entities, and the bundled expat (2.4 or
newer) limits entity expansion. Geometry (``visual``, ``collision``, ``package://`` meshes) and
other elements (``transmission``, ``gazebo``, ``ros2_control``) are not read.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, List, Optional, Tuple
from xml.etree import ElementTree

from inverse_dynamics.mathematics.model import (
    check_gravity, check_inertia, combine_bodies, ConfigError, DEFAULT_GRAVITY, Frame,
    INERTIA_KEYS, inertia_matrix, JOINT_NAME_PATTERN, make_joint, make_model, model_to_parameters,
    RobotModel, rpy_to_matrix)
import numpy as np

MOVABLE_TYPES = ('revolute', 'continuous', 'prismatic')
URDF_JOINT_TYPES = MOVABLE_TYPES + ('fixed', 'floating', 'planar')
_XACRO_NAMESPACE = '{http://www.ros.org/wiki/xacro}'
_DRAKE_NAMESPACE = '{http://drake.mit.edu}'


def _is_drake(tag) -> bool:
    """Return whether an element is Drake's (its namespace, or a bare ``drake:`` prefix)."""
    return str(tag).startswith((_DRAKE_NAMESPACE, 'drake:'))


def matrix_to_rpy(rotation) -> np.ndarray:
    """
    Return fixed-axis roll, pitch, yaw angles of a rotation matrix (inverse of rpy_to_matrix).

    Yaw is taken first and removed, so roll and pitch come from well-conditioned entries: the
    angles reproduce the matrix to round-off even at pitch = +-pi/2, where only roll + yaw (or
    roll - yaw) is defined.

    :param rotation: a 3x3 rotation matrix.
    :return: (roll, pitch, yaw) [rad], pitch in [-pi/2, pi/2].
    """
    matrix = np.asarray(rotation, dtype=float)
    yaw = math.atan2(matrix[1, 0], matrix[0, 0])
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    # Rz(-yaw) R = Ry(pitch) Rx(roll) = [[cp, sp sr, sp cr], [0, cr, -sr], [-sp, cp sr, cp cr]]
    cos_pitch = cos_yaw * matrix[0, 0] + sin_yaw * matrix[1, 0]
    cos_roll = -sin_yaw * matrix[0, 1] + cos_yaw * matrix[1, 1]
    sin_roll = sin_yaw * matrix[0, 2] - cos_yaw * matrix[1, 2]
    pitch = math.atan2(-matrix[2, 0], cos_pitch)
    roll = math.atan2(sin_roll, cos_roll)
    return np.array([roll, pitch, yaw])


@dataclass(frozen=True)
class _Pose:
    """A rigid transform; ``None`` parts are exactly identity, which keeps exact values exact."""

    rotation: Optional[np.ndarray] = None
    translation: Optional[np.ndarray] = None

    def then(self, other: '_Pose') -> '_Pose':
        """Return self * other (other expressed in self's frame)."""
        if self.rotation is None:
            rotation = other.rotation
            moved = other.translation
        else:
            rotation = self.rotation if other.rotation is None else self.rotation @ other.rotation
            moved = None if other.translation is None else self.rotation @ other.translation
        if self.translation is None:
            translation = moved
        else:
            translation = self.translation if moved is None else self.translation + moved
        return _Pose(rotation, translation)

    def point(self, vector: np.ndarray) -> np.ndarray:
        moved = vector if self.rotation is None else self.rotation @ vector
        return moved if self.translation is None else moved + self.translation

    def tensor(self, inertia: np.ndarray) -> np.ndarray:
        if self.rotation is None:
            return inertia
        return self.rotation @ inertia @ self.rotation.T


@dataclass(frozen=True)
class _Origin:
    """An ``<origin>`` as written (exact numbers) and as a pose."""

    xyz: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: Tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def pose(self) -> _Pose:
        rotation = rpy_to_matrix(self.rpy) if any(self.rpy) else None
        translation = np.array(self.xyz) if any(self.xyz) else None
        return _Pose(rotation, translation)


@dataclass(frozen=True)
class _Body:
    """A rigid body: mass [kg], CoM [m] and inertia about the CoM [kg m^2], in one frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    @property
    def is_empty(self) -> bool:
        return self.mass == 0.0 and not np.any(self.inertia)


@dataclass(frozen=True)
class _UrdfLink:
    name: str
    inertial: Optional[ElementTree.Element]  # read (and checked) only if it enters the model


@dataclass(frozen=True)
class _UrdfJoint:
    name: str
    joint_type: str
    parent: str
    child: str
    origin: _Origin
    axis: Tuple[float, float, float]
    effort_limit: float
    mimic: Optional[Tuple[str, float, float]]  # (leader, multiplier, offset)
    damping: float = 0.0  # <dynamics damping>: viscous friction [N m s/rad | N s/m]
    friction: float = 0.0  # <dynamics friction>: Coulomb friction [N m | N]


class _Parser:
    """Read the URDF elements that dynamics need, raising ConfigError that names the element."""

    def __init__(self, source: str):
        self.source = source

    def error(self, where: str, message: str) -> ConfigError:
        return ConfigError(f'{self.source}: {where}: {message}')

    def number(self, text, where: str, what: str) -> float:
        try:
            value = float(text)
        except (TypeError, ValueError):
            raise self.error(where, f'{what}: expected a number, got {text!r}') from None
        if not math.isfinite(value):  # the message quotes the text as written
            raise self.error(where, f'{what}: must be finite, got {text!r}')
        return value

    def vector(self, text, where: str, what: str) -> Tuple[float, float, float]:
        parts = str(text).split()
        try:
            values = tuple(float(part) for part in parts)
        except ValueError:
            values = ()
        if len(values) != 3:
            raise self.error(where, f'{what}: expected 3 numbers, got {text!r}')
        for value in values:
            if not math.isfinite(value):
                raise self.error(where, f'{what}: must be finite, got {text!r}')
        return values

    def single(self, element, tag: str, where: str, required: bool = False):
        found = element.findall(tag)
        if len(found) > 1:
            raise self.error(where, f'has {len(found)} <{tag}> elements, expected at most one')
        if not found:
            if required:
                raise self.error(where, f'missing <{tag}>')
            return None
        return found[0]

    def origin(self, element, where: str) -> _Origin:
        origin = self.single(element, 'origin', where)
        if origin is None:
            return _Origin()
        if 'quat_xyzw' in origin.attrib:
            raise self.error(where, 'origin quat_xyzw: not supported, write rpy instead')
        return _Origin(
            xyz=self.vector(origin.get('xyz', '0 0 0'), where, 'origin xyz'),
            rpy=self.vector(origin.get('rpy', '0 0 0'), where, 'origin rpy'))

    def name(self, element, kind: str, index: int) -> str:
        name = element.get('name')
        if not name:
            raise self.error(f'{kind} #{index + 1}', 'missing the name attribute')
        return name

    def link(self, element, name: str) -> _UrdfLink:
        return _UrdfLink(name, self.single(element, 'inertial', f'link {name!r}'))

    def body(self, link: _UrdfLink) -> Tuple[Optional[_Body], _Pose]:
        """Return a link's body and the pose of its inertial frame in the link frame."""
        if link.inertial is None:
            return None, _Pose()
        where = f'link {link.name!r}'
        inertial = link.inertial
        mass_element = self.single(inertial, 'mass', f'{where}: inertial', required=True)
        mass = self.number(mass_element.get('value'), where, 'inertial mass value')
        if mass < 0.0:
            raise self.error(where, f'inertial mass value: must be >= 0, got {mass!r}')
        inertia_element = self.single(inertial, 'inertia', f'{where}: inertial', required=True)
        entries = []
        for key in INERTIA_KEYS:
            if key not in inertia_element.attrib:
                raise self.error(where, f'inertial inertia: missing the {key} attribute '
                                        f'(it needs {", ".join(INERTIA_KEYS)})')
            entries.append(self.number(inertia_element.get(key), where, f'inertial inertia {key}'))
        inertia = check_inertia(inertia_matrix(*entries),
                                f'{self.source}: {where}: inertial inertia')
        origin = self.origin(inertial, f'{where}: inertial')
        return _Body(mass, np.array(origin.xyz), inertia), _Pose(origin.pose.rotation)

    def joint(self, element, name: str) -> _UrdfJoint:
        where = f'joint {name!r}'
        joint_type = element.get('type')
        if joint_type not in URDF_JOINT_TYPES:
            raise self.error(where, f'type: must be one of {", ".join(URDF_JOINT_TYPES)}, '
                                    f'got {joint_type!r}')
        ends = []
        for tag in ('parent', 'child'):
            end = self.single(element, tag, where, required=True)
            if not end.get('link'):
                raise self.error(where, f'<{tag}>: missing the link attribute')
            ends.append(end.get('link'))
        axis = (1.0, 0.0, 0.0)  # the URDF default
        axis_element = self.single(element, 'axis', where)
        if axis_element is not None and joint_type in MOVABLE_TYPES:
            axis = self.vector(axis_element.get('xyz', '1 0 0'), where, 'axis xyz')
            if not any(axis):
                raise self.error(where, f'axis xyz: must be a non-zero vector, got '
                                        f'{axis_element.get("xyz")!r}')
        effort_limit = math.inf
        limit = self.single(element, 'limit', where)
        if limit is not None and limit.get('effort') is not None:
            effort = self.number(limit.get('effort'), where, 'limit effort')
            if effort < 0.0:
                raise self.error(where, f'limit effort: must be >= 0, got {effort!r}')
            if effort > 0.0:  # URDF writes 0 for "no limit"
                effort_limit = effort
        mimic = None
        mimic_element = self.single(element, 'mimic', where)
        if mimic_element is not None:
            if not mimic_element.get('joint'):
                raise self.error(where, 'mimic: missing the joint attribute')
            mimic = (mimic_element.get('joint'),
                     self.number(mimic_element.get('multiplier', '1'), where, 'mimic multiplier'),
                     self.number(mimic_element.get('offset', '0'), where, 'mimic offset'))
        dynamics = self.single(element, 'dynamics', where)
        damping = friction = 0.0
        if dynamics is not None:
            damping = self.number(dynamics.get('damping', '0'), where, 'dynamics damping')
            friction = self.number(dynamics.get('friction', '0'), where, 'dynamics friction')
            for what, value in (('damping', damping), ('friction', friction)):
                if value < 0.0:
                    raise self.error(where, f'dynamics {what}: must be >= 0, got {value!r}')
        return _UrdfJoint(name=name, joint_type=joint_type, parent=ends[0], child=ends[1],
                          origin=self.origin(element, where), axis=axis,
                          effort_limit=effort_limit, mimic=mimic, damping=damping,
                          friction=friction)

    def rotor_inertias(self, robot) -> Dict[str, Tuple[float, float]]:
        """
        Return joint name -> (rotor inertia, gear ratio) of the transmissions that give them.

        Drake's URDF extension (``<transmission>``: ``<joint name>`` and ``<actuator>`` with
        ``drake:rotor_inertia`` [kg m^2 | kg] and ``drake:gear_ratio`` values) is the one
        common arm descriptions carry; the standard ``mechanicalReduction`` alone gives no
        rotor inertia.
        """
        found = {}
        for index, transmission in enumerate(robot.findall('transmission')):
            where = f'transmission {transmission.get("name") or f"#{index + 1}"!r}'
            joints = transmission.findall('joint')
            values = {}
            for actuator in transmission.findall('actuator'):
                for child in actuator:
                    local = str(child.tag).rsplit('}', 1)[-1].rsplit(':', 1)[-1]
                    if local in ('rotor_inertia', 'gear_ratio') and _is_drake(child.tag):
                        values[local] = self.number(child.get('value'), where,
                                                    f'drake:{local} value')
            if 'rotor_inertia' not in values or len(joints) != 1:
                continue
            if values['rotor_inertia'] < 0.0:
                raise self.error(where, f'drake:rotor_inertia value: must be >= 0, got '
                                        f'{values["rotor_inertia"]!r}')
            found[joints[0].get('name')] = (values['rotor_inertia'],
                                            values.get('gear_ratio', 1.0))
        return found


class _Tree:
    """The link tree of a URDF: one parent joint per link, one root, no loops."""

    def __init__(self, xml, source: str):
        self.source = source
        parser = _Parser(source)
        self.parser = parser
        try:
            robot = ElementTree.fromstring(xml)
        except ElementTree.ParseError as error:
            raise ConfigError(f'{source}: not well-formed XML: {error}') from error
        except (TypeError, ValueError) as error:
            raise ConfigError(f'{source}: not a URDF document: {error}') from error
        if robot.tag != 'robot':
            raise ConfigError(f'{source}: root element is <{robot.tag}>, expected <robot>')
        if any(isinstance(child.tag, str) and child.tag.startswith(_XACRO_NAMESPACE)
               for child in robot.iter()):
            raise ConfigError(f'{source}: contains xacro elements: run xacro on it first and '
                              'convert its output')

        self.links: Dict[str, _UrdfLink] = {}
        for index, element in enumerate(robot.findall('link')):
            name = parser.name(element, 'link', index)
            if name in self.links:
                raise parser.error(f'link {name!r}', 'defined twice')
            self.links[name] = parser.link(element, name)
        if not self.links:
            raise ConfigError(f'{source}: <robot> has no <link>')

        self.joints: Dict[str, _UrdfJoint] = {}
        self.parent_joint: Dict[str, _UrdfJoint] = {}
        self.child_joints: Dict[str, List[_UrdfJoint]] = {name: [] for name in self.links}
        for index, element in enumerate(robot.findall('joint')):
            name = parser.name(element, 'joint', index)
            if name in self.joints:
                raise parser.error(f'joint {name!r}', 'defined twice')
            joint = parser.joint(element, name)
            for role, link in (('parent', joint.parent), ('child', joint.child)):
                if link not in self.links:
                    raise parser.error(f'joint {name!r}', f'{role} link {link!r} is not defined '
                                                          f'(no <link name="{link}">)')
            if joint.parent == joint.child:
                raise parser.error(f'joint {name!r}', f'connects link {joint.child!r} to itself '
                                                      '(a loop)')
            if joint.child in self.parent_joint:
                other = self.parent_joint[joint.child].name
                raise parser.error(f'link {joint.child!r}', f'has several parent joints '
                                                            f'({other!r}, {name!r}): a URDF is a '
                                                            'tree, loops are not supported')
            self.joints[name] = joint
            self.parent_joint[joint.child] = joint
            self.child_joints[joint.parent].append(joint)

        for joint in self.joints.values():
            if joint.mimic is not None and joint.mimic[0] not in self.joints:
                raise parser.error(f'joint {joint.name!r}', f'mimic: joint {joint.mimic[0]!r} '
                                                            'is not defined')
        roots = [name for name in self.links if name not in self.parent_joint]
        if not roots:
            raise ConfigError(f'{source}: every link has a parent joint, so the joints form a '
                              'loop (a URDF is a tree with one root link)')
        if len(roots) > 1:
            raise ConfigError(f'{source}: several root links (links without a parent joint): '
                              f'{", ".join(roots)}; a URDF is one tree')
        self.root = roots[0]
        unreached = set(self.links) - set(self.subtree(self.root))
        if unreached:
            loop = [name for name in self.links if name in unreached]
            raise ConfigError(f'{source}: the joints form a loop through links '
                              f'{", ".join(loop)} (not connected to the root link '
                              f'{self.root!r})')
        self.rotor_inertias = parser.rotor_inertias(robot)

    def subtree(self, link: str) -> List[str]:
        """Return ``link`` and every link below it, depth first in document order."""
        found, stack = [], [link]
        while stack:
            name = stack.pop()
            found.append(name)
            stack.extend(joint.child for joint in reversed(self.child_joints[name]))
        return found

    def path(self, base: str, tip: str) -> List[_UrdfJoint]:
        """Return the joints from ``base`` down to ``tip``."""
        joints, link = [], tip
        while link != base:
            joint = self.parent_joint.get(link)
            if joint is None:
                raise ConfigError(f'{self.source}: tip link {tip!r} is not below base link '
                                  f'{base!r}')
            joints.append(joint)
            link = joint.parent
        return joints[::-1]

    def check_link(self, name: str, role: str) -> str:
        if name not in self.links:
            listed = ', '.join(self.links)
            raise ConfigError(f'{self.source}: {role} {name!r}: no such link (links: {listed})')
        return name

    def default_tip(self, base: str) -> str:
        """Return the end of the only movable path below ``base``, or raise ConfigError."""
        below = self.subtree(base)
        movable = [self.parent_joint[name] for name in below[1:]
                   if self.parent_joint[name].joint_type != 'fixed']
        if not movable:
            raise ConfigError(f'{self.source}: no movable joint below base link {base!r}')
        movable_links = {joint.child for joint in movable}
        ends = [joint.child for joint in movable
                if not any(link in movable_links for link in self.subtree(joint.child)[1:])]
        if len(ends) == 1:
            return ends[0]
        paths = [[joint.parent for joint in self.path(base, end)] for end in ends]
        branch = base
        for links in zip(*paths):
            if len(set(links)) > 1:
                break
            branch = links[0]
        raise ConfigError(f'{self.source}: the tree has several movable paths below link '
                          f'{base!r}, branching at link {branch!r}; choose the tip link '
                          "(urdf_to_params --tip LINK, or the node's tip_link parameter): one "
                          f'of {", ".join(ends)}, or {branch!r} or a link above it (the movable '
                          'joints past the tip are then locked)')


def _lock_pose(joint: _UrdfJoint, position: float) -> _Pose:
    """Return the joint's motion at a locked position (rad or m) about or along its axis."""
    if position == 0.0 or joint.joint_type not in MOVABLE_TYPES:
        return _Pose()
    axis = np.array(joint.axis) / np.linalg.norm(joint.axis)
    if joint.joint_type == 'prismatic':
        return _Pose(None, position * axis)
    skew = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                     [-axis[1], axis[0], 0.0]])
    rotation = np.eye(3) + math.sin(position) * skew + (1.0 - math.cos(position)) * skew @ skew
    return _Pose(rotation, None)


def _merge(bodies: List[_Body]) -> _Body:
    """Return one body equivalent to rigidly joined bodies in one frame."""
    if not bodies:
        return _Body(0.0, np.zeros(3), np.zeros((3, 3)))
    return _Body(*combine_bodies((body.mass, body.com, body.inertia) for body in bodies))


def _floats(values) -> List[float]:
    return [float(value) for value in values]


def _locked_position(tree: _Tree, joint: _UrdfJoint, chain_names) -> float:
    """Return where a movable joint off the chain is locked: 0, or a mimic joint's position."""
    steps = []  # (multiplier, offset) of each mimic link, from this joint up to its leaders
    seen = set()
    while joint.mimic is not None:  # a loop, not recursion: mimic chains can be long
        leader_name, multiplier, offset = joint.mimic
        where = f'joint {joint.name!r}'
        if leader_name in chain_names:
            raise tree.parser.error(where, f'mimics chain joint {leader_name!r}: a locked joint '
                                           'cannot follow a moving one')
        seen.add(joint.name)
        if leader_name in seen:
            raise tree.parser.error(where, 'mimic joints follow each other in a loop')
        steps.append((multiplier, offset))
        joint = tree.joints[leader_name]
    position = 0.0
    for multiplier, offset in reversed(steps):
        position = multiplier * position + offset
    return position


@dataclass
class _Assembly:
    """The chain's joint origins and bodies, and what was merged, locked or dropped."""

    origins: Dict[int, Tuple[np.ndarray, Tuple[float, ...]]] = field(default_factory=dict)
    bodies: Dict[int, List[_Body]] = field(default_factory=dict)
    carried: Dict[int, List[str]] = field(default_factory=dict)
    locked: List[Tuple[_UrdfJoint, float]] = field(default_factory=list)
    on_base: List[str] = field(default_factory=list)
    frames: Dict[str, Frame] = field(default_factory=dict)  # every link, in its owner's frame


def _assemble(tree: _Tree, base: str, chain: List[_UrdfJoint]) -> _Assembly:
    """
    Walk the base's subtree and attach every link to its owner.

    The owner is the last chain joint above the link (its index), or the fixed base (-1). Each
    link's pose is carried in its owner's frame: a chain joint's origin is the pose of its frame
    in the previous owner's, and every body is expressed in its owner's frame.
    """
    index_of = {joint.name: index for index, joint in enumerate(chain)}
    assembly = _Assembly(bodies={index: [] for index in range(len(chain))},
                         carried={index: [] for index in range(len(chain))})
    stack = [(base, -1, _Pose())]
    while stack:
        link_name, owner, pose = stack.pop()
        link = tree.links[link_name]
        assembly.frames[link_name] = Frame(
            owner, np.eye(3) if pose.rotation is None else pose.rotation,
            np.zeros(3) if pose.translation is None else pose.translation)
        if owner < 0:
            if link.inertial is not None:
                assembly.on_base.append(link_name)
        else:
            body, body_pose = tree.parser.body(link)
            if body is not None and not body.is_empty:
                tensor_pose = pose.then(body_pose)
                assembly.bodies[owner].append(_Body(body.mass, pose.point(body.com),
                                                    tensor_pose.tensor(body.inertia)))
                if link_name != chain[owner].child:
                    assembly.carried[owner].append(link_name)
        below = []
        for joint in tree.child_joints[link_name]:
            if joint.name in index_of:
                index = index_of[joint.name]
                xyz = pose.point(np.array(joint.origin.xyz))
                if pose.rotation is None:  # keep the written angles exact
                    rpy = joint.origin.rpy
                else:
                    rpy = tuple(matrix_to_rpy(pose.then(joint.origin.pose).rotation))
                assembly.origins[index] = (xyz, rpy)
                below.append((joint.child, index, _Pose()))
            elif joint.joint_type == 'fixed':
                below.append((joint.child, owner, pose.then(joint.origin.pose)))
            else:
                position = _locked_position(tree, joint, index_of)
                assembly.locked.append((joint, position))
                motion = _lock_pose(joint, position)
                below.append((joint.child, owner, pose.then(joint.origin.pose).then(motion)))
        stack.extend(reversed(below))
    return assembly


def _chain_joint(tree: _Tree, joint: _UrdfJoint, origin, bodies: List[_Body], friction: bool):
    """Return the model joint of one chain joint, the body it carries and its drive."""
    xyz, rpy = origin
    body = _merge(bodies)
    if body.mass == 0.0:
        if np.any(body.inertia):
            raise tree.parser.error(
                f'joint {joint.name!r}', f'its body (link {joint.child!r} and the links fixed '
                'to it) has mass 0 but a non-zero inertia, which the model cannot hold: give '
                'the link a mass or a zero inertia')
        body = _Body(0.0, np.zeros(3), np.zeros((3, 3)))  # the CoM of nothing: anywhere
    rotor, ratio = tree.rotor_inertias.get(joint.name, (0.0, 1.0))
    return make_joint(
        joint.name, 'prismatic' if joint.joint_type == 'prismatic' else 'revolute',
        axis=_floats(joint.axis), origin_xyz=_floats(xyz), origin_rpy=_floats(rpy),
        mass=float(body.mass), com=_floats(body.com), inertia=body.inertia,
        effort_limit=joint.effort_limit, armature=rotor * ratio * ratio,
        viscous_friction=joint.damping if friction else 0.0,
        coulomb_friction=joint.friction if friction else 0.0, source=tree.source)


def _check_chain(tree: _Tree, chain: List[_UrdfJoint]):
    for joint in chain:
        where = f'joint {joint.name!r}'
        if joint.joint_type not in MOVABLE_TYPES:
            raise tree.parser.error(where, f'a {joint.joint_type} joint cannot be in the chain '
                                           '(revolute, continuous and prismatic joints can; '
                                           'fixed ones are merged)')
        if joint.mimic is not None:
            raise tree.parser.error(where, f'mimics joint {joint.mimic[0]!r}: a mimic joint '
                                           'cannot be in the chain (each model joint is '
                                           'independent); end the chain before it')
        if not JOINT_NAME_PATTERN.match(joint.name):
            raise tree.parser.error(where, 'a chain joint name must be letters, digits and '
                                           'underscores, starting with a letter (it becomes a '
                                           'ROS parameter name)')


def convert_urdf(xml, base_link: Optional[str] = None, tip_link: Optional[str] = None,
                 gravity=DEFAULT_GRAVITY, source: str = '<urdf>', friction: bool = True):
    """
    Convert the serial chain of a URDF into a robot model, and say what the conversion did.

    :param xml: the URDF document (``str``, or ``bytes`` as read from a file).
    :param base_link: first link of the chain (``None`` or empty: the URDF's root link).
    :param tip_link: last link of the chain (``None`` or empty: the end of the only movable
        path below the base; several movable paths are an error that lists the candidates).
    :param gravity: gravitational acceleration in the base link's frame [m/s^2].
    :param source: what to call the document in messages (a file name).
    :param friction: read the joints' ``<dynamics damping friction>`` as viscous and Coulomb
        friction (as Gazebo and Pinocchio read them); false leaves friction out.
    :return: ``(model, notes)``: the :class:`~inverse_dynamics.mathematics.model.RobotModel`,
        validated by the same checks as a parameter file, with the URDF's links as named frames,
        and human-readable notes on what the conversion did (chain, merged bodies, locked joints,
        friction, armature), for a header comment or a log.
    :raises ConfigError: naming the source and the URDF element.
    """
    gravity = check_gravity(gravity, f'{source}: gravity')
    tree = _Tree(xml, source)
    base = tree.check_link(base_link, 'base link') if base_link else tree.root
    tip = tree.check_link(tip_link, 'tip link') if tip_link else tree.default_tip(base)
    if tip == base:
        raise ConfigError(f'{source}: tip link {tip!r} is the base link: the chain is empty')
    path = tree.path(base, tip)
    chain = [joint for joint in path if joint.joint_type != 'fixed']
    if not chain:
        raise ConfigError(f'{source}: no movable joint between base link {base!r} and tip link '
                          f'{tip!r}')
    _check_chain(tree, chain)
    assembly = _assemble(tree, base, chain)
    model = make_model([_chain_joint(tree, joint, assembly.origins[index],
                                     assembly.bodies[index], friction)
                        for index, joint in enumerate(chain)], gravity, source,
                       frames=assembly.frames)

    names = model.joint_names
    notes = [f'chain: {base} -> {tip}, {len(chain)} joints ({", ".join(names)})']
    last = max(index for index, joint in enumerate(path) if joint.joint_type != 'fixed')
    folded = [joint.name for joint in path[:last] if joint.joint_type == 'fixed']
    if folded:
        notes.append(f'fixed joints folded into the next joint origin: {", ".join(folded)}')
    for index, joint in enumerate(chain):
        if assembly.carried[index]:
            notes.append(f'{joint.name} carries the bodies of '
                         f'{", ".join(assembly.carried[index])} (merged into link {joint.child})')
    if assembly.locked:
        described = []
        for joint, position in assembly.locked:
            text = f'{joint.name} ({joint.joint_type}'
            if joint.mimic is not None:
                text += f', mimics {joint.mimic[0]}'
            described.append(text + (f', at {position!r})' if position else ')'))
        notes.append('movable joints off the chain, locked at 0 (their bodies ride on the link '
                     f'above them): {", ".join(described)}')
    if assembly.on_base:
        notes.append('bodies fixed to the base, no effect on the efforts: '
                     f'{", ".join(assembly.on_base)} (their inertials are not read or checked)')
    outside = len(tree.links) - len(tree.subtree(base))
    if outside:
        notes.append(f'{outside} links outside the subtree of base link {base} are ignored')
    with_dynamics = [joint.name for joint in chain if joint.damping or joint.friction]
    if with_dynamics and friction:
        notes.append('friction from <dynamics>: damping -> friction.viscous, friction -> '
                     f'friction.coulomb, for {", ".join(with_dynamics)}')
    elif with_dynamics:
        notes.append(f'<dynamics> friction of {", ".join(with_dynamics)} left out '
                     '(--no-friction)')
    else:
        notes.append('no <dynamics> damping or friction in the chain: friction 0')
    rotors = [joint.name for joint in chain if joint.name in tree.rotor_inertias]
    if rotors:
        notes.append('armature = drake:rotor_inertia x drake:gear_ratio^2 of the '
                     f'<transmission> of {", ".join(rotors)}')
    else:
        notes.append('no rotor inertia in the URDF (drake:rotor_inertia of a <transmission>): '
                     'armature 0')
    return model, notes


def parameters_from_urdf(xml, base_link: Optional[str] = None, tip_link: Optional[str] = None,
                         gravity=DEFAULT_GRAVITY, source: str = '<urdf>'):
    """
    Convert the serial chain of a URDF into the nested ``ros__parameters`` of this package.

    The arguments are those of :func:`convert_urdf`.

    :return: ``(parameters, notes)``: the nested parameter map of the model
        (:func:`inverse_dynamics.mathematics.model.model_to_parameters`) and the conversion notes.
    :raises ConfigError: naming the source and the URDF element.
    """
    model, notes = convert_urdf(xml, base_link, tip_link, gravity, source)
    return model_to_parameters(model), notes


def model_from_urdf(xml, base_link: Optional[str] = None, tip_link: Optional[str] = None,
                    gravity=DEFAULT_GRAVITY, source: str = '<urdf>') -> RobotModel:
    """
    Build a validated robot model from the serial chain of a URDF (see :func:`convert_urdf`).

    :param xml: the URDF document (``str``, or ``bytes`` as read from a file).
    :param base_link: first link of the chain (``None`` or empty: the URDF's root link).
    :param tip_link: last link of the chain (``None`` or empty: the single movable path's end).
    :param gravity: gravitational acceleration in the base link's frame [m/s^2].
    :param source: what to call the document in messages (a file name).
    :return: a :class:`inverse_dynamics.mathematics.model.RobotModel`.
    :raises ConfigError: naming the source and the URDF element or parameter.
    """
    return convert_urdf(xml, base_link, tip_link, gravity, source)[0]
