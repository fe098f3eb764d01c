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
Forward kinematics and centre-of-mass Jacobians of a serial chain at one state (numpy only).

Legend (SI units, REP 103; every vector in base-frame axes; i, j = 1..N in text, 0-based in
arrays): q joint positions [rad | m]; frame i is joint i's frame after its motion, the frame its
link is fixed to, with orientation R_i and origin o_i [m]; z_i the unit axis of joint i; p_i
link i's centre of mass [m]; Jv_i and Jw_i (3 x N) its linear and angular Jacobians, so that
the centre-of-mass velocity is Jv_i qd [m/s] and the link's angular velocity Jw_i qd [rad/s].

Method (Spong, Hutchinson, Vidyasagar 2006, ch. 4 (sec. 4.6) and sec. 7.4; the seed document
lists Jv_i and Jw_i the same way), with joint i's origin (xyz_i, R(rpy_i)) in frame i - 1 and
its axis a_i in its own frame:

- frames: R_i = R_{i-1} R(rpy_i) Rot(a_i, q_i) for a revolute joint (R(rpy_i) for a prismatic
  one), o_i = o_{i-1} + R_{i-1} (xyz_i + R(rpy_i) a_i q_i) with the q_i term for prismatic
  joints only; z_i = R_{i-1} R(rpy_i) a_i = R_i a_i; p_i = o_i + R_i com_i.
- column j <= i of link i's Jacobians: revolute joint j: Jv = z_j x (p_i - o_j), Jw = z_j;
  prismatic joint j: Jv = z_j, Jw = 0. Columns j > i are zero (joint j does not move link i).
"""

from dataclasses import dataclass
import math
from typing import Tuple

from inverse_dynamics.mathematics.model import RobotModel, rpy_to_matrix
import numpy as np


@dataclass(frozen=True, eq=False)
class Kinematics:
    """
    The pose of every joint frame and link centre of mass at one state, in base-frame axes.

    ``rotations`` (N, 3, 3): R_i, frame i to base; ``origins`` (N, 3) [m]: o_i; ``axes`` (N, 3):
    unit joint axes z_i; ``centres_of_mass`` (N, 3) [m]: p_i.
    """

    rotations: np.ndarray
    origins: np.ndarray
    axes: np.ndarray
    centres_of_mass: np.ndarray


def _positions(model: RobotModel, q) -> np.ndarray:
    array = np.asarray(q, dtype=np.float64)
    if array.shape != (model.dof,):
        raise ValueError(f'q: expected {model.dof} values for joints '
                         f'{", ".join(model.joint_names)}, got shape {array.shape}')
    if not np.all(np.isfinite(array)):
        raise ValueError(f'q: values must be finite, got {array.tolist()}')
    return array


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Return the rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues' formula)."""
    cross = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                      [-axis[1], axis[0], 0.0]])
    return (math.cos(angle) * np.eye(3) + math.sin(angle) * cross
            + (1.0 - math.cos(angle)) * np.outer(axis, axis))


def forward_kinematics(model: RobotModel, q) -> Kinematics:
    """
    Return the pose of each joint frame and each link's centre of mass at q.

    Frame i is joint i's frame after its motion (see the module docstring).

    :param model: the robot.
    :param q: joint positions [rad | m], model joint order.
    :return: a :class:`Kinematics` (base-frame axes, m).
    :raises ValueError: if q has the wrong shape or a value that is not finite.
    """
    q = _positions(model, q)
    dof = model.dof
    rotations = np.empty((dof, 3, 3))
    origins = np.empty((dof, 3))
    axes = np.empty((dof, 3))
    centres = np.empty((dof, 3))
    rotation = np.eye(3)
    origin = np.zeros(3)
    for i, joint in enumerate(model.joints):
        fixed = rotation @ rpy_to_matrix(joint.origin_rpy)
        axes[i] = fixed @ joint.axis
        origin = origin + rotation @ joint.origin_xyz
        if joint.is_prismatic:
            origin = origin + axes[i] * q[i]
            rotation = fixed
        else:
            rotation = fixed @ _axis_rotation(joint.axis, q[i])
        rotations[i] = rotation
        origins[i] = origin
        centres[i] = origin + rotation @ joint.com
    for array in (rotations, origins, axes, centres):
        array.flags.writeable = False
    return Kinematics(rotations=rotations, origins=origins, axes=axes, centres_of_mass=centres)


def com_jacobians(model: RobotModel, q) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return every link's centre-of-mass linear and angular Jacobians at q, in base-frame axes.

    Column j of link i's Jacobians is z_j x (p_i - o_j) and z_j for a revolute joint j, z_j and
    0 for a prismatic one, zero for j > i (Spong et al. 2006, sec. 4.6).

    :param model: the robot.
    :param q: joint positions [rad | m].
    :return: (linear, angular), each of shape (N, 3, N): ``linear[i]`` is Jv of link i + 1
        [m/rad | 1], ``angular[i]`` its Jw [1 | rad/m].
    :raises ValueError: if q has the wrong shape or a value that is not finite.
    """
    frames = forward_kinematics(model, q)
    dof = model.dof
    linear = np.zeros((dof, 3, dof))
    angular = np.zeros((dof, 3, dof))
    for j, joint in enumerate(model.joints):
        axis = frames.axes[j]
        if joint.is_prismatic:
            linear[j:, :, j] = axis
        else:
            linear[j:, :, j] = np.cross(axis, frames.centres_of_mass[j:] - frames.origins[j])
            angular[j:, :, j] = axis
    return linear, angular


def kinematics_dict(model: RobotModel, q) -> dict:
    """
    Return the frames, centres of mass and Jacobians at q as plain lists, ready for JSON.

    :param model: the robot.
    :param q: joint positions [rad | m].
    :return: ``{'joint_names', 'q', 'links'}``; each link holds ``joint``, ``origin`` [m],
        ``rotation`` (3 x 3, frame to base), ``axis``, ``com`` [m], ``Jv`` and ``Jw`` (3 x N),
        all in base-frame axes at full precision.
    :raises ValueError: if q has the wrong shape or a value that is not finite.
    """
    frames = forward_kinematics(model, q)
    linear, angular = com_jacobians(model, q)
    links = [{
        'joint': joint.name,
        'origin': frames.origins[i].tolist(),
        'rotation': frames.rotations[i].tolist(),
        'axis': frames.axes[i].tolist(),
        'com': frames.centres_of_mass[i].tolist(),
        'Jv': linear[i].tolist(),
        'Jw': angular[i].tolist(),
    } for i, joint in enumerate(model.joints)]
    return {'joint_names': list(model.joint_names), 'q': _positions(model, q).tolist(),
            'links': links}


def _rows(matrix: np.ndarray, precision: int) -> str:
    return np.array2string(matrix, precision=precision, floatmode='fixed', suppress_small=True,
                           max_line_width=200, sign=' ')


def kinematics_text(model: RobotModel, q, precision: int = 4) -> str:
    """
    Return the frames, centres of mass and Jacobians at q as text, laid out like the seed document.

    Per link: the frame origin o_i and rotation R_i, the centre of mass p_i, then ``Jiv =`` and
    ``Jiw =`` (3 x N) as in the document; base-frame axes, m and rad.

    :param model: the robot.
    :param q: joint positions [rad | m].
    :param precision: decimals of every number.
    :return: the text, lines joined by newlines (no trailing newline).
    :raises ValueError: if q is not a valid state or precision not an integer >= 0.
    """
    if isinstance(precision, bool) or not isinstance(precision, int) or precision < 0:
        raise ValueError(f'precision: expected an integer >= 0, got {precision!r}')
    frames = forward_kinematics(model, q)
    linear, angular = com_jacobians(model, q)
    lines = ['joints: ' + ' '.join(model.joint_names),
             'q = ' + _rows(_positions(model, q), precision)]
    for i, joint in enumerate(model.joints):
        index = i + 1
        lines += [
            f'link {index} ({joint.name}, {joint.joint_type}):',
            f'o{index} = {_rows(frames.origins[i], precision)} m',
            f'R{index} =\n{_rows(frames.rotations[i], precision)}',
            f'p{index} = {_rows(frames.centres_of_mass[i], precision)} m',
            f'J{index}v =\n{_rows(linear[i], precision)}',
            f'J{index}w =\n{_rows(angular[i], precision)}',
        ]
    return '\n'.join(lines)
