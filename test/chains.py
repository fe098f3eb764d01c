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
Robot models for the core tests, and the same chains as Pinocchio models (the oracle).

Small chains of given joints, random chains, and a Pinocchio model built from the same numbers.
"""

import math

from inverse_dynamics import (
    coriolis_matrix, gravity_vector, mass_and_coriolis, mass_matrix, model_from_parameters)
from inverse_dynamics.mathematics.model import flatten_parameters, rpy_to_matrix
import numpy as np
import pinocchio as pin


def joint(kind, axis, mass, com, inertia=(0, 0, 0, 0, 0, 0), xyz=(0, 0, 0), rpy=(0, 0, 0)):
    return {'type': kind, 'axis': [float(v) for v in axis], 'mass': float(mass),
            'com': [float(v) for v in com], 'origin_xyz': [float(v) for v in xyz],
            'origin_rpy': [float(v) for v in rpy],
            'inertia': dict(zip(('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz'),
                                (float(v) for v in inertia)))}


def chain_model(joints, gravity=(0.0, 0.0, -9.81), payload=None):
    tree = {'joints': [f'j{index}' for index in range(len(joints))],
            'gravity': [float(v) for v in gravity]}
    tree.update({f'j{index}': joint for index, joint in enumerate(joints)})
    if payload is not None:
        tree['payload'] = payload
    return model_from_parameters(flatten_parameters(tree), 'test')


def random_chain(rng, dof):
    """Return a random serial chain: mixed joints, random axes and origins, dense inertias."""
    joints = []
    for _ in range(dof):
        principal = rng.uniform(0.05, 0.6, 3) ** 2
        mass = rng.uniform(0.1, 5.0)
        # principal moments of a box with these squared half-sizes: always physical
        moments = mass / 3 * np.array([principal[1] + principal[2], principal[0] + principal[2],
                                       principal[0] + principal[1]])
        rotation = rpy_to_matrix(rng.uniform(-math.pi, math.pi, 3))
        inertia = rotation @ np.diag(moments) @ rotation.T
        joints.append(joint(
            'prismatic' if rng.random() < 0.3 else 'revolute',
            rng.normal(size=3) * rng.uniform(0.5, 2.0), mass, rng.uniform(-0.3, 0.3, 3),
            inertia[np.triu_indices(3)], rng.uniform(-0.5, 0.5, 3),
            rng.uniform(-math.pi, math.pi, 3)))
    return chain_model(joints, gravity=rng.normal(size=3) * 5.0)


def pinocchio_model(model):
    """Return the same chain as a Pinocchio model, built from the same numbers."""
    chain = pin.Model()
    parent = 0
    for joint in model.joints:
        kind = (pin.JointModelPrismaticUnaligned if joint.is_prismatic
                else pin.JointModelRevoluteUnaligned)
        parent = chain.addJoint(parent, kind(joint.axis),
                                pin.SE3(rpy_to_matrix(joint.origin_rpy), joint.origin_xyz),
                                joint.name)
        chain.appendBodyToJoint(parent, pin.Inertia(joint.mass, joint.com, joint.inertia),
                                pin.SE3.Identity())
    chain.gravity = pin.Motion(model.gravity, np.zeros(3))
    return chain


def assert_matrices_match(model, chain, data, q, qd):
    """Assert that M, C and g (each way the API gives them) equal Pinocchio's at (q, qd)."""
    expected_mass = pin.crba(chain, data, q).copy()
    expected_mass = np.triu(expected_mass) + np.triu(expected_mass, 1).T
    mass, coriolis = mass_and_coriolis(model, q, qd)
    assert_close(mass, expected_mass)
    assert_close(mass_matrix(model, q), expected_mass)
    assert_close(coriolis, pin.computeCoriolisMatrix(chain, data, q, qd))
    assert_close(coriolis_matrix(model, q, qd), pin.computeCoriolisMatrix(chain, data, q, qd))
    assert_close(gravity_vector(model, q), pin.computeGeneralizedGravity(chain, data, q))


def assert_close(actual, expected, rtol=1e-9):
    """Assert agreement to rtol relative to the largest entry of the reference."""
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)
