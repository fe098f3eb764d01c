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
A frame at an offset from its joint (random ones on random chains) has Pinocchio's
``getFrameJacobian``.
"""

from dataclasses import replace
import math

from chains import assert_close, pinocchio_model, random_chain
from inverse_dynamics import frame_jacobian, inverse_dynamics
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
