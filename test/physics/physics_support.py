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
Helpers of the physics tests: robot files, MuJoCo's own reading of a URDF, and its terms.

:func:`mujoco_terms` returns MuJoCo's M (``mj_fullM``), C qd + g (``qfrc_bias``), tau
(``mj_inverse``) and the 6 x dof Jacobian of a body's origin (``mj_jac``), for the joints of a
model picked by name out of a MuJoCo model that may have more (the locked joints of a URDF).
"""

import importlib.metadata
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
from support import CONFIG
import yaml

UR5 = 'ur_description/urdf/ur5_robot.urdf'
# What the test pads a URDF with where MuJoCo refuses its inertials (the plant's floors).
MASS_FLOOR = 1e-12
MOMENT_FLOOR = 1e-12
TRIANGLE_MARGIN = 1e-9  # relative: MuJoCo diagonalizes the tensor again, with its own round-off


def example_robot(relative: str) -> str:
    """Return the text of a URDF shipped by the example-robot-data package."""
    robots = importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots')
    return (Path(robots) / relative).read_text(encoding='utf-8')


def robot_files():
    """Return the shipped robot files: config/*.yaml whose joints have a type (not controllers)."""
    found = []
    for path in sorted(CONFIG.glob('*.yaml')):
        document = yaml.safe_load(path.read_text(encoding='utf-8')) or {}
        for entry in document.values():
            parameters = (entry or {}).get('ros__parameters') or {}
            joints = parameters.get('joints') or []
            if joints and 'type' in (parameters.get(joints[0]) or {}):
                found.append(path)
                break
    return found


def _moments_for_mujoco(inertia: np.ndarray, moving: bool):
    """Return the tensor with its principal moments raised for MuJoCo, or None if it does."""
    moments, axes = np.linalg.eigh(inertia)
    a, b, c = moments
    floor = MOMENT_FLOOR if moving else 0.0
    if min(a, b, c) >= floor and a + b >= c:
        return None
    a, b, c = (max(float(value), floor) for value in moments)
    if a + b < c * (1.0 + TRIANGLE_MARGIN):
        a = b = max(a, b, c * (1.0 + TRIANGLE_MARGIN) / 2.0)
    return axes @ np.diag([a, b, c]) @ axes.T


def urdf_mujoco_accepts(xml: str):
    """
    Return a copy of a URDF padded where MuJoCo refuses its inertials, and what was padded.

    A link moved by a movable joint gets a mass of at least MASS_FLOOR and moments of at least
    MOMENT_FLOOR; a tensor whose principal moments violate A + B >= C gets its two smaller
    moments raised. Both readers then read the same physical numbers.

    :param xml: the URDF.
    :return: (the URDF text, the names of the padded links).
    """
    root = ElementTree.fromstring(xml)
    moved = {joint.find('child').get('link') for joint in root.iter('joint')
             if joint.get('type') in ('revolute', 'continuous', 'prismatic')}
    padded = []
    for link in root.iter('link'):
        name = link.get('name')
        inertial = link.find('inertial')
        if inertial is None:
            if name not in moved:
                continue
            inertial = ElementTree.SubElement(link, 'inertial')
            ElementTree.SubElement(inertial, 'mass', value='0')
            ElementTree.SubElement(inertial, 'inertia', dict.fromkeys(
                ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz'), '0'))
        mass_element, inertia_element = inertial.find('mass'), inertial.find('inertia')
        keys = ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')
        values = [float(inertia_element.get(key, '0')) for key in keys]
        inertia = np.array([[values[0], values[1], values[2]], [values[1], values[3], values[4]],
                            [values[2], values[4], values[5]]])
        mass = float(mass_element.get('value'))
        moving = name in moved
        new_inertia = _moments_for_mujoco(inertia, moving)
        new_mass = max(mass, MASS_FLOOR) if moving else mass
        if new_mass == mass and new_inertia is None:
            continue
        padded.append(name)
        mass_element.set('value', repr(new_mass))
        if new_inertia is not None:
            for key, (row, column) in zip(keys, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2),
                                                 (2, 2))):
                inertia_element.set(key, repr(float(new_inertia[row, column])))
    return ElementTree.tostring(root, encoding='unicode'), padded


def locked_positions(xml: str, chain_names):
    """Return where the URDF's movable joints off the chain are locked: 0 or a mimic offset."""
    joints = {joint.get('name'): joint for joint in ElementTree.fromstring(xml).iter('joint')}

    def position(name, depth=0):
        mimic = joints[name].find('mimic')
        if mimic is None or depth > len(joints):
            return 0.0
        return (float(mimic.get('multiplier', '1')) * position(mimic.get('joint'), depth + 1)
                + float(mimic.get('offset', '0')))

    return {name: position(name) for name, joint in joints.items()
            if joint.get('type') in ('revolute', 'continuous', 'prismatic')
            and name not in chain_names}


class MujocoTerms:
    """MuJoCo's dynamics of a model's joints, picked by name out of a MuJoCo model."""

    def __init__(self, mujoco, mj_model, joint_names, locked=None, base_body=None, tip_body=None):
        """
        Index the joints, lock the others and find the base frame's rotation.

        :param mujoco: the module.
        :param mj_model: MuJoCo's model (limits, damping and friction are switched off here).
        :param joint_names: the package model's joints, in its order.
        :param locked: joint name -> position for MuJoCo's joints that are not the model's.
        :param base_body: the body whose frame is the model's base (None: the world).
        :param tip_body: the body of the last joint (None: that joint's body).
        """
        self.mujoco = mujoco
        self.model = mj_model
        mj_model.opt.disableflags |= (
            mujoco.mjtDisableBit.mjDSBL_CONSTRAINT | mujoco.mjtDisableBit.mjDSBL_DAMPER
            | mujoco.mjtDisableBit.mjDSBL_SPRING)
        self.data = mujoco.MjData(mj_model)
        ids = [mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name)
               for name in joint_names]
        assert min(ids) >= 0, f'MuJoCo has no joint of some of {joint_names}'
        self.dofs = np.array([mj_model.jnt_dofadr[index] for index in ids])
        self.positions = np.array([mj_model.jnt_qposadr[index] for index in ids])
        self.reference = np.zeros(mj_model.nq)
        for name, value in (locked or {}).items():
            index = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name)
            self.reference[mj_model.jnt_qposadr[index]] = value
        self.tip = (mj_model.jnt_bodyid[ids[-1]] if tip_body is None else
                    mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, tip_body))
        self.rotation = np.eye(3)
        if base_body is not None:
            body = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, base_body)
            self.data.qpos[:] = self.reference
            mujoco.mj_kinematics(mj_model, self.data)
            self.rotation = self.data.xmat[body].reshape(3, 3).copy()

    def set_gravity(self, gravity):
        """Give MuJoCo the model's gravity [m/s^2], which is in the base frame."""
        self.model.opt.gravity[:] = self.rotation @ np.asarray(gravity, dtype=float)

    def terms(self, q, qd, qdd):
        """
        Return MuJoCo's (M, C qd + g, tau, J) at one state of the model's joints.

        :return: M (dof x dof), the bias (dof), tau (dof), and the tip body origin's Jacobian
            (6 x dof: linear, then angular rows) in base axes.
        """
        mujoco, model, data = self.mujoco, self.model, self.data
        data.qpos[:] = self.reference
        data.qvel[:] = 0.0
        data.qpos[self.positions] = q
        data.qvel[self.dofs] = qd
        mujoco.mj_forward(model, data)
        mass = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, mass)
        bias = data.qfrc_bias[self.dofs].copy()
        linear, angular = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jac(model, data, linear, angular, data.xpos[self.tip].copy(), self.tip)
        jacobian = np.vstack([self.rotation.T @ linear, self.rotation.T @ angular])
        data.qacc[:] = 0.0  # mj_forward wrote the locked joints' accelerations: they are 0
        data.qacc[self.dofs] = qdd
        mujoco.mj_inverse(model, data)
        tau = data.qfrc_inverse[self.dofs].copy()
        return (mass[np.ix_(self.dofs, self.dofs)], bias, tau, jacobian[:, self.dofs])


def random_states(dof: int, count: int, seed: int = 0):
    """Return ``count`` seeded random (q, qd, qdd), each entry in [-2, 2]."""
    generator = np.random.default_rng(seed)
    return [tuple(generator.uniform(-2.0, 2.0, (3, dof))) for _ in range(count)]
