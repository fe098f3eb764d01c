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

"""Numeric forward kinematics and CoM Jacobians against Pinocchio and the seed document."""

import json
import math
import subprocess
import sys

from chains import pinocchio_model
from inverse_dynamics import load_model, mass_matrix, model_from_parameters
from inverse_dynamics.mathematics.kinematics import (
    com_jacobians, forward_kinematics, kinematics_dict, kinematics_text)
from inverse_dynamics.mathematics.model import rpy_to_matrix
import numpy as np
import pinocchio as pin
import pytest
import seed_case
from support import CONFIG

# The state of the seed document (q in rad and m) and its parameters [m].
SEED_Q = seed_case.Q
D1, A1, A2, B1, B2, B4Z, B5X, B5Y, B5Z, B6Z = 0.6, 0.1, 0.4, 0.35, 0.2, 0.1, 0.1, 0.1, 0.1, 0.1


def random_chain(rng, dof):
    """Return a random chain: mixed joint types, random axes, origins, rpy and dense inertias."""
    parameters = {'joints': [f'j{index}' for index in range(dof)],
                  'gravity': (rng.normal(size=3) * 5.0).tolist()}
    for index in range(dof):
        moments = rng.uniform(0.01, 0.5, 3)
        rotation = rpy_to_matrix(rng.uniform(-math.pi, math.pi, 3))
        inertia = rotation @ np.diag(moments[[1, 0, 0]] + moments[[2, 2, 1]]) @ rotation.T
        name = f'j{index}'
        parameters.update({
            f'{name}.type': 'prismatic' if rng.random() < 0.3 else 'revolute',
            f'{name}.axis': (rng.normal(size=3) * rng.uniform(0.5, 2.0)).tolist(),
            f'{name}.mass': float(rng.uniform(0.1, 5.0)),
            f'{name}.com': rng.uniform(-0.3, 0.3, 3).tolist(),
            f'{name}.origin_xyz': rng.uniform(-0.5, 0.5, 3).tolist(),
            f'{name}.origin_rpy': rng.uniform(-math.pi, math.pi, 3).tolist(),
        })
        parameters.update({f'{name}.inertia.{key}': float(inertia[row, col]) for key, row, col in (
            ('ixx', 0, 0), ('ixy', 0, 1), ('ixz', 0, 2), ('iyy', 1, 1), ('iyz', 1, 2),
            ('izz', 2, 2))})
    return model_from_parameters(parameters, 'random')


def pinocchio_chain(model):
    """Return the chain as a Pinocchio model with a frame at each link's CoM, and the frames."""
    chain = pinocchio_model(model)
    frames = [chain.addFrame(pin.Frame(f'{joint.name}_com', index, pin.SE3(np.eye(3), joint.com),
                                       pin.FrameType.OP_FRAME))
              for index, joint in enumerate(model.joints, start=1)]
    return chain, frames


@pytest.mark.parametrize('seed_value', range(60))
def test_random_chain_matches_pinocchio(seed_value):
    rng = np.random.default_rng(3000 + seed_value)
    model = random_chain(rng, dof=1 + seed_value % 8)
    chain, frames = pinocchio_chain(model)
    data = chain.createData()
    for _ in range(2):
        q = rng.uniform(-3, 3, model.dof)
        pin.computeJointJacobians(chain, data, q)
        pin.updateFramePlacements(chain, data)
        poses = forward_kinematics(model, q)
        linear, angular = com_jacobians(model, q)
        for i, frame in enumerate(frames):
            expected = pin.getFrameJacobian(chain, data, frame,
                                            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            expected = expected.reshape(6, model.dof)
            np.testing.assert_allclose(linear[i], expected[:3], rtol=0, atol=1e-12)
            np.testing.assert_allclose(angular[i], expected[3:], rtol=0, atol=1e-12)
            np.testing.assert_allclose(poses.centres_of_mass[i], data.oMf[frame].translation,
                                       rtol=0, atol=1e-12)
            np.testing.assert_allclose(poses.rotations[i], data.oMi[i + 1].rotation,
                                       rtol=0, atol=1e-12)
            np.testing.assert_allclose(poses.origins[i], data.oMi[i + 1].translation,
                                       rtol=0, atol=1e-12)
            joint = model.joints[i]
            np.testing.assert_allclose(poses.axes[i], poses.rotations[i] @ joint.axis,
                                       rtol=0, atol=1e-12)


def test_jacobians_give_the_mass_matrix():
    # M = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i (Spong et al. 2006, eq. 7.55)
    # against the RNEA-based mass_matrix: the kinematics and the dynamics agree.
    rng = np.random.default_rng(17)
    model = random_chain(rng, dof=7)
    for _ in range(5):
        q = rng.uniform(-3, 3, 7)
        poses = forward_kinematics(model, q)
        linear, angular = com_jacobians(model, q)
        mass = sum(joint.mass * jv.T @ jv + jw.T @ rotation @ joint.inertia @ rotation.T @ jw
                   for joint, jv, jw, rotation in zip(model.joints, linear, angular,
                                                      poses.rotations))
        np.testing.assert_allclose(mass, mass_matrix(model, q), rtol=0, atol=1e-12)


def seed_document_centres(q, rigid_link5):
    """Return the six CoM positions of the seed document's formulas at q (base frame, m)."""
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c12, s12 = math.cos(q[0] + q[1]), math.sin(q[0] + q[1])
    link3 = np.array([A1 * c1 + A2 * c12, A1 * s1 + A2 * s12, D1 - q[2]])
    link4 = link3 + [0, 0, -B4Z]
    if rigid_link5:
        # seed_robot_rigid.yaml: (b5x, b5y) fixed in link 5, turning with q1 + q2 + q4 + q5
        angle = q[0] + q[1] + q[3] + q[4]
        offset = [B5X * math.cos(angle) - B5Y * math.sin(angle),
                  B5X * math.sin(angle) + B5Y * math.cos(angle), 0.0]
    else:
        # seed_robot.yaml leaves out the document's constant base-axes (b5x, b5y) offset
        offset = [0.0, 0.0, 0.0]
    link5 = link4 + offset + np.array([0, 0, -B5Z])
    return np.array([
        [0, 0, B1],
        [A1 * c1 + B2 * c12, A1 * s1 + B2 * s12, D1],
        link3,
        link4,
        link5,
        [link4[0], link4[1], link4[2] - B5Z - B6Z],
    ])


@pytest.mark.parametrize('name, rigid_link5', [
    ('seed_robot.yaml', False),
    ('seed_robot_rigid.yaml', True),
])
def test_seed_robot_matches_the_document_link_positions(name, rigid_link5):
    model = load_model(CONFIG / name)
    rng = np.random.default_rng(5)
    for q in [SEED_Q] + list(rng.uniform(-2, 2, (5, 6))):
        np.testing.assert_allclose(forward_kinematics(model, q).centres_of_mass,
                                   seed_document_centres(q, rigid_link5), rtol=0, atol=1e-12)


def test_seed_robot_matches_the_document_jacobians():
    model = load_model(CONFIG / 'seed_robot.yaml')
    linear, angular = com_jacobians(model, SEED_Q)
    s1, c1 = math.sin(SEED_Q[0]), math.cos(SEED_Q[0])
    s12, c12 = math.sin(SEED_Q[0] + SEED_Q[1]), math.cos(SEED_Q[0] + SEED_Q[1])
    # J3v as printed in the document
    np.testing.assert_allclose(linear[2], [
        [-A2 * s12 - A1 * s1, -A2 * s12, 0, 0, 0, 0],
        [A2 * c12 + A1 * c1, A2 * c12, 0, 0, 0, 0],
        [0, 0, -1, 0, 0, 0]], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(linear[0], np.zeros((3, 6)))
    # Jw_i: z for each revolute joint up to i (the prismatic q3 adds no column)
    columns = [[1, 0, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0],
               [1, 1, 0, 1, 0, 0], [1, 1, 0, 1, 1, 0], [1, 1, 0, 1, 1, 1]]
    for jw, row in zip(angular, columns):
        np.testing.assert_array_equal(jw, [[0] * 6, [0] * 6, row])


def test_dict_holds_the_arrays_and_survives_json():
    model = random_chain(np.random.default_rng(23), dof=4)
    q = np.array([0.3, -1.2, 0.4, 2.0])
    loaded = json.loads(json.dumps(kinematics_dict(model, q)))
    poses = forward_kinematics(model, q)
    linear, angular = com_jacobians(model, q)
    assert loaded['joint_names'] == list(model.joint_names)
    assert loaded['q'] == q.tolist()
    for i, link in enumerate(loaded['links']):
        assert link['joint'] == model.joint_names[i]
        np.testing.assert_array_equal(link['origin'], poses.origins[i])
        np.testing.assert_array_equal(link['rotation'], poses.rotations[i])
        np.testing.assert_array_equal(link['axis'], poses.axes[i])
        np.testing.assert_array_equal(link['com'], poses.centres_of_mass[i])
        np.testing.assert_array_equal(link['Jv'], linear[i])
        np.testing.assert_array_equal(link['Jw'], angular[i])


def _block(lines, header, rows):
    start = lines.index(header)
    text = ' '.join(lines[start + 1:start + 1 + rows]).replace('[', ' ').replace(']', ' ')
    return np.array(text.split(), dtype=float).reshape(rows, -1)


def test_text_lists_each_link_in_the_document_layout():
    model = load_model(CONFIG / 'seed_robot.yaml')
    text = kinematics_text(model, SEED_Q, precision=6)
    lines = text.split('\n')
    linear, angular = com_jacobians(model, SEED_Q)
    poses = forward_kinematics(model, SEED_Q)
    for i in range(6):
        np.testing.assert_allclose(_block(lines, f'J{i + 1}v =', 3), linear[i], atol=5e-7)
        np.testing.assert_allclose(_block(lines, f'J{i + 1}w =', 3), angular[i], atol=5e-7)
        np.testing.assert_allclose(_block(lines, f'R{i + 1} =', 3), poses.rotations[i],
                                   atol=5e-7)
        line = next(line for line in lines if line.startswith(f'p{i + 1} = '))
        np.testing.assert_allclose(
            np.array(line.split('[')[1].split(']')[0].split(), dtype=float),
            poses.centres_of_mass[i], atol=5e-7)
    assert lines[0] == 'joints: ' + ' '.join(model.joint_names)


@pytest.mark.parametrize('call, message', [
    (lambda model: forward_kinematics(model, [0.0] * 5), 'expected 6 values'),
    (lambda model: com_jacobians(model, np.zeros((6, 1))), 'expected 6 values'),
    (lambda model: com_jacobians(model, [0.0] * 5 + [math.nan]), 'must be finite'),
    (lambda model: forward_kinematics(model, [math.inf] + [0.0] * 5), 'must be finite'),
    (lambda model: kinematics_dict(model, []), 'expected 6 values'),
    (lambda model: kinematics_text(model, [0.0] * 7), 'expected 6 values'),
    (lambda model: kinematics_text(model, [0.0] * 6, precision=-1), 'precision'),
    (lambda model: kinematics_text(model, [0.0] * 6, precision=2.5), 'precision'),
])
def test_bad_input_raises_a_specific_error(call, message):
    model = load_model(CONFIG / 'seed_robot.yaml')
    with pytest.raises(ValueError, match=message):
        call(model)


def test_kinematics_needs_neither_sympy_nor_ros():
    code = ('import sys, inverse_dynamics.mathematics.kinematics; '
            'print(sorted(name for name in ("sympy", "rclpy") if name in sys.modules))')
    output = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            check=True).stdout
    assert output.strip() == '[]'
