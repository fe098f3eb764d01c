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
Jacobians at frames, a commanded tip wrench and the estimated wrench, against Pinocchio.

The tip's J equals Pinocchio's ``getJointJacobian`` of the last joint (``LOCAL`` for the tip's
axes, ``LOCAL_WORLD_ALIGNED`` for the base's), and tau + J^T w equals Pinocchio's ``rnea`` with
the opposite wrench -w applied to the last joint as an external force (expressed in its frame).
A frame at an offset from its joint (random ones on random chains, UR5's ``tool0`` and the
Panda's hand from their URDFs) has Pinocchio's ``getFrameJacobian``; the least-squares wrench
of J^T F (Pinocchio's J) at such a frame is F, and with fewer than six joints numpy's
pseudo-inverse solution.
"""

from dataclasses import replace
import importlib.metadata
import math
from pathlib import Path

from chains import assert_close, chain_model, joint, pinocchio_model, random_chain
from inverse_dynamics import external_wrench, frame_jacobian, inverse_dynamics, model_from_urdf
from inverse_dynamics.mathematics.dynamics import prepare, tip_jacobian, wrench_efforts
from inverse_dynamics.mathematics.model import Frame, rpy_to_matrix
import numpy as np
import pinocchio as pin
import pytest

_REFERENCES = {'frame': pin.ReferenceFrame.LOCAL, 'base': pin.ReferenceFrame.LOCAL_WORLD_ALIGNED}


@pytest.mark.parametrize('seed_value', range(120))
def test_jacobian_and_wrench_efforts_match_pinocchio(seed_value):
    rng = np.random.default_rng(9000 + seed_value)
    model = random_chain(rng, dof=2 + seed_value % 7)
    chain = pinocchio_model(model)
    data = chain.createData()
    last = chain.njoints - 1
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, (3, model.dof))
        wrench = rng.normal(size=6) * 10
        pin.computeJointJacobians(chain, data, q)
        pin.updateFramePlacements(chain, data)
        for frame, reference in (('tip', pin.ReferenceFrame.LOCAL),
                                 ('base', pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)):
            expected = pin.getJointJacobian(chain, data, last, reference)
            assert_close(tip_jacobian(model, q, frame), expected)
        # The last link exerts w on its environment: the environment exerts -w on it.
        rotation = data.oMi[last].rotation
        for frame, local in (('tip', wrench),
                             ('base', np.concatenate([rotation.T @ wrench[:3],
                                                      rotation.T @ wrench[3:]]))):
            external = [pin.Force.Zero() for _ in range(chain.njoints)]
            external[last] = pin.Force(-local[:3], -local[3:])
            expected = pin.rnea(chain, data, q, qd, qdd, external)
            assert_close(inverse_dynamics(model, q, qd, qdd)
                         + wrench_efforts(model, q, wrench, frame), expected)


def test_the_saturated_kernel_adds_the_wrench_before_clipping():
    rng = np.random.default_rng(3)
    model = random_chain(rng, dof=5)
    prepared = prepare(model)
    q, qd, qdd = rng.uniform(-1, 1, (3, 5))
    wrench = rng.normal(size=6) * 20
    tau, flags = np.empty(5), np.zeros(5, dtype=bool)
    assert prepared.saturated_inverse_dynamics_wrench(q, qd, qdd, qd, wrench, False, tau,
                                                      flags) == 0
    expected = inverse_dynamics(model, q, qd, qdd) + wrench_efforts(model, q, wrench, 'base')
    assert_close(tau, expected, rtol=1e-12)


def test_a_pure_force_along_a_prismatic_axis_is_that_joint_s_effort():
    from chains import chain_model, joint

    model = chain_model([joint('prismatic', (0, 0, 1), 1.0, (0, 0, 0))], gravity=(0, 0, 0))
    np.testing.assert_allclose(wrench_efforts(model, [0.3], [0, 0, 7.0, 0, 0, 0]), [7.0])
    np.testing.assert_allclose(tip_jacobian(model, [0.3]), [[0], [0], [1], [0], [0], [0]])


def test_bad_wrench_and_frame_are_refused():
    from chains import chain_model, joint

    model = chain_model([joint('revolute', (0, 0, 1), 1.0, (0, 0, 0))])
    with pytest.raises(ValueError, match='wrench: expected 6 values'):
        wrench_efforts(model, [0.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="frame: must be one of base, tip, got 'world'"):
        tip_jacobian(model, [0.0], 'world')


def example_robot(relative: str) -> str:
    """Return the text of a URDF shipped by the example-robot-data package."""
    robots = importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots')
    return (Path(robots) / relative).read_text(encoding='utf-8')


@pytest.mark.parametrize('seed_value', range(40))
def test_jacobians_at_offset_frames_match_pinocchio_s_frame_jacobian(seed_value):
    rng = np.random.default_rng(9500 + seed_value)
    model = random_chain(rng, dof=1 + seed_value % 8)
    chain = pinocchio_model(model)
    frames = dict(model.frames)
    for index in range(model.dof):
        rotation = rpy_to_matrix(rng.uniform(-math.pi, math.pi, 3))
        translation = rng.uniform(-0.4, 0.4, 3)
        frames[f'offset{index}'] = Frame(index, rotation, translation)
        chain.addFrame(pin.Frame(f'offset{index}', index + 1, pin.SE3(rotation, translation),
                                 pin.FrameType.OP_FRAME))
    model = replace(model, frames=frames)
    data = chain.createData()
    for _ in range(3):
        q = rng.uniform(-2, 2, model.dof)
        pin.computeJointJacobians(chain, data, q)
        pin.updateFramePlacements(chain, data)
        for index in range(model.dof):
            for axes, reference in _REFERENCES.items():
                expected = pin.getFrameJacobian(chain, data, chain.getFrameId(f'offset{index}'),
                                                reference).reshape(6, model.dof)  # 1 joint: 1-D
                assert_close(frame_jacobian(model, q, f'offset{index}', axes), expected)
        # A joint's own frame is its joint's Jacobian; the last one's is the tip's.
        for axes in _REFERENCES:
            assert_close(frame_jacobian(model, q, axes=axes),
                         tip_jacobian(model, q, 'tip' if axes == 'frame' else 'base'),
                         rtol=1e-15)
        np.testing.assert_array_equal(frame_jacobian(model, q, 'base'), 0.0)


@pytest.mark.parametrize('relative, tip, frame', [
    ('ur_description/urdf/ur5_robot.urdf', None, 'tool0'),
    ('ur_description/urdf/ur5_robot.urdf', None, 'ee_link'),
    ('panda_description/urdf/panda.urdf', 'panda_hand', 'panda_hand'),
    ('panda_description/urdf/panda.urdf', 'panda_hand', 'panda_link8'),
], ids=['ur5_tool0', 'ur5_ee_link', 'panda_hand', 'panda_link8'])
def test_urdf_frames_have_pinocchio_s_jacobian_and_the_wrench_there_is_found(
        relative, tip, frame):
    xml = example_robot(relative)
    model = model_from_urdf(xml, tip_link=tip, source=Path(relative).name)
    assert frame in model.frames and model.frames[frame].joint == model.dof - 1
    chain = pin.buildModelFromXML(xml)
    chain = pin.buildReducedModel(chain, [index for index in range(1, chain.njoints)
                                          if chain.names[index] not in model.joint_names],
                                  pin.neutral(chain))
    assert tuple(chain.names)[1:] == model.joint_names
    data = chain.createData()
    rng = np.random.default_rng(17)
    checked = 0
    while checked < 20:
        q = rng.uniform(-math.pi, math.pi, model.dof)
        pin.computeJointJacobians(chain, data, q)
        pin.updateFramePlacements(chain, data)
        for axes, reference in _REFERENCES.items():
            expected = pin.getFrameJacobian(chain, data, chain.getFrameId(frame), reference)
            assert_close(frame_jacobian(model, q, frame, axes), expected)
        local = pin.getFrameJacobian(chain, data, chain.getFrameId(frame), _REFERENCES['frame'])
        if np.linalg.svd(local, compute_uv=False).min() < 0.05:
            continue  # near a singularity the damping's bias is not small: not this check
        checked += 1
        applied = np.concatenate([rng.normal(size=3) * 20.0, rng.normal(size=3) * 2.0])
        torques = local.T @ applied  # what a wrench on the frame does to the joints
        rotation = data.oMf[chain.getFrameId(frame)].rotation
        in_base = np.concatenate([rotation @ applied[:3], rotation @ applied[3:]])
        for axes, expected in (('frame', applied), ('base', in_base)):
            estimate = external_wrench(model, q, torques, frame, axes)
            np.testing.assert_allclose(estimate, expected, rtol=0,
                                       atol=1e-6 * np.abs(expected).max())


def test_with_fewer_than_six_joints_the_wrench_is_the_smallest_that_explains_the_torques():
    model = chain_model([joint('revolute', (0, 0, 1), 2.0, (0.5, 0, 0)),
                         joint('revolute', (0, 0, 1), 1.5, (0.4, 0, 0), xyz=(1.0, 0, 0))])
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, torques = rng.uniform(-2, 2, (2, 2))
        jacobian = frame_jacobian(model, q, axes='base')
        estimate = external_wrench(model, q, torques, axes='base')
        np.testing.assert_allclose(estimate, np.linalg.pinv(jacobian.T) @ torques, rtol=0,
                                   atol=1e-6)
        np.testing.assert_allclose(jacobian.T @ estimate, torques, rtol=0, atol=1e-6)
    # An exact pseudo-inverse (damping 0) where the Jacobian has full column rank.
    np.testing.assert_allclose(external_wrench(model, q, torques, axes='base', damping=0.0),
                               np.linalg.pinv(jacobian.T) @ torques, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize('call, message', [
    (lambda model: frame_jacobian(model, [0.0, 0.0], 'tool9'),
     r"frame: 'tool9' is not a frame of test \(one of base, j0, j1\)"),
    (lambda model: frame_jacobian(model, [0.0, 0.0], 3),
     r'frame: must be a string \(a frame name\), got 3'),
    (lambda model: frame_jacobian(model, [0.0, 0.0], 'j1', 'world'),
     r"axes: must be one of frame, base, got 'world'"),
    (lambda model: frame_jacobian(model, [0.0], 'j1'),
     r'q: expected 2 values for joints j0, j1, got shape \(1,\)'),
    (lambda model: external_wrench(model, [0.0, 0.0], [1.0, 2.0], 'base'),
     r"frame: 'base' is fixed to the base: no joint moves it"),
    (lambda model: external_wrench(model, [0.0, 0.0], [1.0, 2.0], 'j1', 'tip'),
     r"axes: must be one of frame, base, got 'tip'"),
    (lambda model: external_wrench(model, [0.0, 0.0], [1.0], 'j1'),
     r'external_torques: expected 2 values for joints j0, j1, got shape \(1,\)'),
    (lambda model: external_wrench(model, [0.0, math.nan], [1.0, 2.0]),
     r'q: values must be finite, got \[0.0, nan\]'),
    (lambda model: external_wrench(model, [0.0, 0.0], [1.0, 2.0], damping=-1.0),
     r'damping: must be a finite number >= 0, got -1.0'),
    (lambda model: external_wrench(model, [0.0, 0.0], [1.0, 2.0], damping=math.inf),
     r'damping: must be a finite number >= 0, got inf'),
    (lambda model: external_wrench(model, [0.0, 0.0], [1.0, 2.0], 'j0', damping=0.0),
     r"damping: 0 at a singular configuration of frame 'j0'"),
], ids=['unknown_frame', 'frame_not_a_string', 'bad_axes', 'short_q', 'base_frame',
        'bad_wrench_axes', 'short_torques', 'nan_q', 'negative_damping', 'infinite_damping',
        'singular_without_damping'])
def test_bad_frames_and_wrench_arguments_are_refused(call, message):
    model = chain_model([joint('revolute', (0, 0, 1), 2.0, (0.5, 0, 0)),
                         joint('revolute', (0, 0, 1), 1.5, (0.4, 0, 0), xyz=(1.0, 0, 0))])
    with pytest.raises(ValueError, match=message):
        call(model)
