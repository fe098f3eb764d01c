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
MuJoCo as an independent oracle: M, C qd + g, tau and the tip Jacobian equal MuJoCo's.

MuJoCo's ``mj_fullM`` (M), ``qfrc_bias`` (C qd + g), ``mj_inverse`` (tau = M qdd + C qd + g)
and ``mj_jac`` (the origin of the last joint's body) must equal the package's to 1e-9 at
random states, with MuJoCo's joint limits, damping and friction switched off:

- on every URDF of the tests and the shipped ones (and UR5), read by MuJoCo itself, geometry
  stripped: an independent reading of the file. Where MuJoCo refuses what the package reads
  (massless moving links, tensors against the triangle inequality) both read the same minimally
  padded copy. MuJoCo does not read Drake's rotor inertia, so the model's armature is given to
  MuJoCo's joints;
- on every shipped robot file and URDF, and on random chains with a payload and armature,
  through the package's own MJCF: against the model the plant simulates (padded) and against
  the model itself.
"""

import dataclasses
from pathlib import Path

from chains import random_chain
from inverse_dynamics import load_model
from inverse_dynamics.mathematics.dynamics import inverse_dynamics, mass_matrix, tip_jacobian
from inverse_dynamics.mathematics.model import make_payload, with_payload
from inverse_dynamics.robot_files.urdf import model_from_urdf
import numpy as np
from physics_support import (
    example_robot, locked_positions, MujocoTerms, random_states, robot_files, UR5,
    urdf_mujoco_accepts)
import pytest
from support import CONFIG, URDF_FIXTURES

mujoco = pytest.importorskip('mujoco')

from inverse_dynamics.plant import simulation_model, urdf_for_mujoco  # noqa: E402, I100

TOLERANCE = 1e-9
GRAVITY = (0.8, -1.7, -9.6)  # not along an axis, so every gravity component is exercised
STATES = 20
# Chains of the URDFs whose default chain is not the one to test (several movable paths).
CHAINS = {
    'gripper.urdf': [{'tip_link': 'hand'}, {'base_link': 'arm_base', 'tip_link': 'tcp'}],
}


def errors(model, terms: MujocoTerms, states=STATES):
    """Return the largest |MuJoCo - package| of M, C qd + g, tau and J at random states."""
    terms.set_gravity(model.gravity)
    largest = dict.fromkeys(('M', 'bias', 'tau', 'J'), 0.0)
    zero = np.zeros(model.dof)
    for q, qd, qdd in random_states(model.dof, states):
        mass, bias, tau, jacobian = terms.terms(q, qd, qdd)
        ours = {'M': mass_matrix(model, q),
                'bias': inverse_dynamics(model, q, qd, zero, include_friction=False),
                'tau': inverse_dynamics(model, q, qd, qdd, include_friction=False),
                'J': tip_jacobian(model, q)}
        for key, theirs in (('M', mass), ('bias', bias), ('tau', tau), ('J', jacobian)):
            largest[key] = max(largest[key], float(np.abs(theirs - ours[key]).max()))
    return largest


def urdf_cases():
    paths = sorted(CONFIG.glob('*.urdf')) + sorted(URDF_FIXTURES.glob('*.urdf'))
    cases = []
    for path in paths:
        for chain in CHAINS.get(path.name, [{}]):
            label = path.name + ''.join(f'-{value}' for value in chain.values())
            cases.append(pytest.param(path, chain, id=label))
    return cases + [pytest.param(UR5, {}, id='ur5_robot.urdf')]


def read_urdf(path):
    return example_robot(path) if isinstance(path, str) else Path(path).read_text('utf-8')


@pytest.mark.parametrize('path, chain', urdf_cases())
def test_urdf_read_by_mujoco_itself(path, chain):
    xml, padded = urdf_mujoco_accepts(read_urdf(path))
    model = model_from_urdf(xml, gravity=GRAVITY, source=str(path), **chain)
    mj_model = mujoco.MjModel.from_xml_string(urdf_for_mujoco(xml))
    terms = MujocoTerms(mujoco, mj_model, model.joint_names,
                        locked=locked_positions(xml, model.joint_names),
                        base_body=chain.get('base_link'), tip_body=None)
    mj_model.dof_armature[terms.dofs] = [joint.armature for joint in model.joints]
    found = errors(model, terms)
    print(f'{path} {chain}: padded {padded or "nothing"}; max errors {found}')
    assert max(found.values()) <= TOLERANCE, found


def model_cases():
    cases = [pytest.param(('yaml', path), id=path.name) for path in robot_files()]
    cases += [pytest.param(('urdf', path, chain), id=values.id)
              for values in urdf_cases() for path, chain in [values.values]]
    return cases


def load_case(case):
    if case[0] == 'yaml':
        return load_model(case[1])
    _, path, chain = case
    return model_from_urdf(read_urdf(path), gravity=GRAVITY, source=str(path), **chain)


def test_the_shipped_robot_files_are_all_checked():
    names = {path.name for path in robot_files()}
    assert {'seed_robot.yaml', 'planar_2r.yaml'} <= names
    assert 'forward_command_controller.yaml' not in names


@pytest.mark.parametrize('case', model_cases())
def test_our_mjcf(case):
    model = load_case(case)
    simulation = simulation_model(model, friction='none')
    terms = MujocoTerms(mujoco, mujoco.MjModel.from_xml_string(simulation.xml),
                        model.joint_names)
    simulated, original = errors(simulation.model, terms), errors(model, terms)
    print(f'{model.source}: max errors against the padded model {simulated}, against the '
          f'model {original}')
    assert max(simulated.values()) <= TOLERANCE, simulated
    assert max(original.values()) <= TOLERANCE, original


@pytest.mark.parametrize('seed', range(4))
def test_our_mjcf_of_random_chains_with_payload_and_armature(seed):
    generator = np.random.default_rng(seed)
    model = random_chain(generator, 5)
    joints = tuple(dataclasses.replace(joint, armature=float(generator.uniform(0.0, 0.5)))
                   for joint in model.joints)
    model = dataclasses.replace(model, joints=joints)
    inertia = np.diag(generator.uniform(0.01, 0.05, 3))
    model = with_payload(model, make_payload(model, 1.3, generator.uniform(-0.2, 0.2, 3),
                                             inertia, model.joint_names[2]))
    simulation = simulation_model(model, friction='none')
    assert simulation.padding == ()
    terms = MujocoTerms(mujoco, mujoco.MjModel.from_xml_string(simulation.xml),
                        model.joint_names)
    found = errors(model, terms)
    assert max(found.values()) <= TOLERANCE, found


def test_the_comparison_catches_a_small_error():
    # The oracle must be able to fail: 1e-6 kg more on one link is seen.
    model = load_model(CONFIG / 'seed_robot.yaml')
    heavier = dataclasses.replace(model, joints=model.joints[:4] + (dataclasses.replace(
        model.joints[4], mass=model.joints[4].mass + 1e-6),) + model.joints[5:])
    terms = MujocoTerms(mujoco, mujoco.MjModel.from_xml_string(
        simulation_model(heavier, friction='none').xml), model.joint_names)
    found = errors(model, terms)
    assert found['bias'] > TOLERANCE and found['tau'] > TOLERANCE
    assert found['J'] <= TOLERANCE  # the Jacobian does not depend on masses
