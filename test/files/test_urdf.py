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
URDF import checked against Pinocchio on the same URDF.

Pinocchio parses the URDF itself (urdfdom), merges fixed joints the same way, and its reduced
model locks the joints that are not in our chain at a reference configuration (zero, or a mimic
joint's offset). Its M (crba, upper triangle), C (computeCoriolisMatrix), g
(computeGeneralizedGravity) and tau (rnea) must equal ours to 1e-9 relative at random states.
"""

import importlib.metadata
import math
from pathlib import Path
import re

from inverse_dynamics.mathematics.dynamics import (
    coriolis_matrix, friction_vector, gravity_vector, inverse_dynamics, mass_matrix)
from inverse_dynamics.mathematics.model import ConfigError, rpy_to_matrix
from inverse_dynamics.robot_files.urdf import (
    convert_urdf, matrix_to_rpy, model_from_urdf, parameters_from_urdf)
import numpy as np
import pinocchio as pin
import pytest

FIXTURES = Path(__file__).resolve().parents[1] / 'urdf'
GRAVITY = (0.8, -1.7, -9.6)  # not along an axis, so every gravity component is exercised
RELATIVE = 1e-9


def example_robot(relative: str) -> str:
    """Return the text of a URDF shipped by the example-robot-data package."""
    robots = importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots')
    return (Path(robots) / relative).read_text(encoding='utf-8')


def fixture(name: str) -> str:
    return (FIXTURES / name).read_text(encoding='utf-8')


def pinocchio_model(xml, joint_names, gravity, base_link=None, locked_at=None):
    """Return Pinocchio's model of ``xml`` reduced to ``joint_names``, the others locked."""
    full = pin.buildModelFromXML(xml)
    reference = pin.neutral(full)
    for name, position in (locked_at or {}).items():
        reference[full.joints[full.getJointId(name)].idx_q] = position
    lock = [index for index in range(1, full.njoints) if full.names[index] not in joint_names]
    reduced = pin.buildReducedModel(full, lock, reference)
    rotation = np.eye(3)
    if base_link is not None:  # our gravity is in the base link frame, Pinocchio's in the root's
        data = full.createData()
        pin.framesForwardKinematics(full, data, reference)
        rotation = data.oMf[full.getFrameId(base_link)].rotation
    reduced.gravity.linear = rotation @ np.array(gravity)
    return reduced


def pinocchio_configuration(reference, q):
    """Return Pinocchio's q of joint angles: continuous joints are (cos, sin) there."""
    configuration = np.zeros(reference.nq)
    for joint in list(reference.joints)[1:]:
        value = q[joint.idx_v]
        if joint.nq == 2:
            configuration[joint.idx_q:joint.idx_q + 2] = (math.cos(value), math.sin(value))
        else:
            configuration[joint.idx_q] = value
    return configuration


def assert_close(actual, expected, what):
    scale = float(np.abs(expected).max()) or 1.0
    np.testing.assert_allclose(actual, expected, rtol=RELATIVE, atol=RELATIVE * scale,
                               err_msg=what)


def assert_matches_pinocchio(model, reference, states=20, seed=0):
    """Compare M, C, g and tau with Pinocchio's at ``states`` random states."""
    assert tuple(reference.names)[1:] == model.joint_names
    assert reference.nv == model.dof
    data = reference.createData()
    rng = np.random.default_rng(seed)
    for _ in range(states):
        q = rng.uniform(-math.pi, math.pi, model.dof)
        qd = rng.normal(0.0, 1.5, model.dof)
        qdd = rng.normal(0.0, 2.0, model.dof)
        q_pin = pinocchio_configuration(reference, q)
        upper = pin.crba(reference, data, q_pin)
        expected_mass = np.triu(upper) + np.triu(upper, 1).T
        assert_close(mass_matrix(model, q), expected_mass, f'M at q={q}')
        assert_close(coriolis_matrix(model, q, qd),
                     pin.computeCoriolisMatrix(reference, data, q_pin, qd), f'C at q={q}')
        assert_close(gravity_vector(model, q),
                     pin.computeGeneralizedGravity(reference, data, q_pin), f'g at q={q}')
        # Pinocchio's dynamics have no friction; it reads <dynamics> into damping, friction.
        assert_close(inverse_dynamics(model, q, qd, qdd, include_friction=False),
                     pin.rnea(reference, data, q_pin, qd, qdd), f'tau at q={q}')
        assert_close(friction_vector(model, qd),
                     reference.damping * qd + reference.friction * np.tanh(qd / 0.01),
                     f'friction at qd={qd}')


# --- real robots --------------------------------------------------------------------------

@pytest.mark.parametrize('relative, tip, expected_joints', [
    ('ur_description/urdf/ur5_robot.urdf', None,
     ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', 'wrist_1_joint',
      'wrist_2_joint', 'wrist_3_joint')),
    ('panda_description/urdf/panda.urdf', 'panda_link8',
     tuple(f'panda_joint{index}' for index in range(1, 8))),
    ('panda_description/urdf/panda.urdf', 'panda_hand',
     tuple(f'panda_joint{index}' for index in range(1, 8))),
], ids=['ur5', 'panda_link8', 'panda_hand'])
def test_example_robots_match_pinocchio(relative, tip, expected_joints):
    xml = example_robot(relative)
    model = model_from_urdf(xml, tip_link=tip, gravity=GRAVITY, source=Path(relative).name)
    assert model.joint_names == expected_joints
    assert_matches_pinocchio(model, pinocchio_model(xml, model.joint_names, GRAVITY))


def test_ur5_default_gravity_and_effort_limits():
    xml = example_robot('ur_description/urdf/ur5_robot.urdf')
    model = model_from_urdf(xml)
    np.testing.assert_array_equal(model.gravity, [0.0, 0.0, -9.81])
    np.testing.assert_array_equal(model.effort_limits, [150.0, 150.0, 150.0, 28.0, 28.0, 28.0])
    assert_matches_pinocchio(model, pinocchio_model(xml, model.joint_names, (0.0, 0.0, -9.81)),
                             states=5)


def test_panda_hand_carries_the_locked_fingers():
    xml = example_robot('panda_description/urdf/panda.urdf')
    parameters, notes = parameters_from_urdf(xml, tip_link='panda_hand')
    # link7 0.735522 kg + hand 0.73 kg + two fingers 0.015 kg each
    assert parameters['panda_joint7']['mass'] == pytest.approx(0.735522 + 0.73 + 0.03, rel=1e-15)
    locked = next(note for note in notes if 'locked' in note)
    assert 'panda_finger_joint1' in locked and 'panda_finger_joint2' in locked


def test_panda_default_tip_is_ambiguous_and_lists_the_fingers():
    with pytest.raises(ConfigError) as raised:
        parameters_from_urdf(example_robot('panda_description/urdf/panda.urdf'),
                             source='panda.urdf')
    message = str(raised.value)
    assert message.startswith('panda.urdf: ')
    assert 'panda_leftfinger' in message and 'panda_rightfinger' in message
    assert "branching at link 'panda_hand'" in message


# --- one hand-written URDF per feature ----------------------------------------------------

FEATURES = [
    pytest.param('inertial_rpy.urdf', {}, {}, id='inertial_rpy'),
    pytest.param('joint_rpy.urdf', {}, {}, id='joint_rpy'),
    pytest.param('fixed_merge.urdf', {}, {}, id='fixed_merge'),
    pytest.param('fixed_merge.urdf', {'tip_link': 'tool'}, {}, id='fixed_merge_tip_tool'),
    pytest.param('continuous.urdf', {}, {}, id='continuous'),
    pytest.param('prismatic.urdf', {}, {}, id='prismatic'),
    pytest.param('massless.urdf', {}, {}, id='massless'),
    pytest.param('effort_limits.urdf', {}, {}, id='effort_limits'),
    pytest.param('gripper.urdf', {'tip_link': 'hand'}, {'right_finger_joint': 0.01},
                 id='locked_past_tip'),
    pytest.param('gripper.urdf', {'base_link': 'arm_base', 'tip_link': 'tcp'},
                 {'right_finger_joint': 0.01}, id='base_below_root'),
]


@pytest.mark.parametrize('name, chain, locked_at', FEATURES)
def test_feature_matches_pinocchio(name, chain, locked_at):
    xml = fixture(name)
    model = model_from_urdf(xml, gravity=GRAVITY, source=name, **chain)
    reference = pinocchio_model(xml, model.joint_names, GRAVITY, chain.get('base_link'),
                                locked_at)
    assert_matches_pinocchio(model, reference)


def test_comparison_catches_an_unrotated_inertia():
    # The check above must be able to fail: drop the inertial rpy of one link and it does.
    xml = fixture('inertial_rpy.urdf')
    wrong = model_from_urdf(xml.replace('rpy="0.4 -0.7 1.1"', ''), gravity=GRAVITY)
    with pytest.raises(AssertionError):
        assert_matches_pinocchio(wrong, pinocchio_model(xml, wrong.joint_names, GRAVITY),
                                 states=3)


def test_inertial_rpy_rotates_the_tensor_and_keeps_the_com():
    parameters, _ = parameters_from_urdf(fixture('inertial_rpy.urdf'))
    shoulder = parameters['shoulder']
    raw = np.array([[0.04, 0.003, -0.002], [0.003, 0.05, 0.001], [-0.002, 0.001, 0.02]])
    rotation = rpy_to_matrix((0.4, -0.7, 1.1))
    inertia = shoulder['inertia']
    converted = np.array([[inertia['ixx'], inertia['ixy'], inertia['ixz']],
                          [inertia['ixy'], inertia['iyy'], inertia['iyz']],
                          [inertia['ixz'], inertia['iyz'], inertia['izz']]])
    np.testing.assert_allclose(converted, rotation @ raw @ rotation.T, rtol=0, atol=1e-16)
    assert not np.allclose(converted, raw)
    assert shoulder['com'] == [0.05, -0.02, 0.3]  # the first link's CoM is copied exactly
    assert shoulder['origin_xyz'] == [0.0, 0.0, 0.1]


def test_joint_origins_are_copied_exactly_when_nothing_is_folded_in():
    parameters, _ = parameters_from_urdf(fixture('joint_rpy.urdf'))
    assert parameters['j2']['origin_rpy'] == [-0.4, 1.5707963267948966, 0.25]
    assert parameters['j2']['origin_xyz'] == [0.0, 0.05, 0.3]
    assert parameters['j2']['axis'] == [0.6, 0.0, 0.8]


def test_fixed_joints_fold_into_origins_and_merge_bodies():
    xml = fixture('fixed_merge.urdf')
    parameters, notes = parameters_from_urdf(xml)
    assert parameters['joints'] == ['j1', 'j2']
    # link1 + bracket + camera, link2 + flange + tool
    assert parameters['j1']['mass'] == pytest.approx(2.0 + 0.7 + 0.2, rel=1e-15)
    assert parameters['j2']['mass'] == pytest.approx(1.5 + 0.4 + 0.9, rel=1e-15)
    # j2's origin is link1_to_bracket * bracket_to_mount * j2 (rotations and translations).
    expected = np.eye(4)
    for xyz, rpy in (((0.3, 0, 0), (0, 0.6, 0)), ((0, 0.05, 0), (0.2, 0, -0.3)),
                     ((0.1, 0, 0), (0, 0, 0.4))):
        step = np.eye(4)
        step[:3, :3], step[:3, 3] = rpy_to_matrix(rpy), xyz
        expected = expected @ step
    np.testing.assert_allclose(rpy_to_matrix(parameters['j2']['origin_rpy']), expected[:3, :3],
                               atol=1e-15)
    np.testing.assert_allclose(parameters['j2']['origin_xyz'], expected[:3, 3], atol=1e-15)
    # world_to_base, a translation, is folded into j1's origin; the written angles stay exact.
    np.testing.assert_allclose(parameters['j1']['origin_xyz'], [0.1, 0.2, 0.5], atol=1e-15)
    assert parameters['j1']['origin_rpy'] == [0.1, 0.0, 0.0]
    text = '\n'.join(notes)
    assert 'world_to_base, link1_to_bracket, bracket_to_mount' in text
    assert 'j1 carries the bodies of camera, bracket' in text
    assert 'j2 carries the bodies of flange, tool' in text
    assert 'bodies fixed to the base, no effect on the efforts: base, base_sensor' in text
    # Fixed bodies past the last movable joint are merged whichever link is the tip.
    assert parameters_from_urdf(xml, tip_link='tool')[0] == parameters
    assert parameters_from_urdf(xml, tip_link='flange')[0] == parameters


def test_continuous_and_prismatic_types():
    parameters, _ = parameters_from_urdf(fixture('continuous.urdf'))
    assert [parameters[name]['type'] for name in parameters['joints']] == ['revolute'] * 3
    parameters, _ = parameters_from_urdf(fixture('prismatic.urdf'))
    assert [parameters[name]['type'] for name in parameters['joints']] == [
        'revolute', 'prismatic', 'prismatic', 'revolute']
    assert parameters['reach']['axis'] == [0.36, 0.48, 0.8]


def test_massless_links_get_zero_mass_com_and_inertia():
    parameters, _ = parameters_from_urdf(fixture('massless.urdf'))
    for name in ('j2', 'j3'):
        assert parameters[name]['mass'] == 0.0
        assert parameters[name]['com'] == [0.0, 0.0, 0.0]
        assert set(parameters[name]['inertia'].values()) == {0.0}
    assert parameters['j4']['mass'] == 0.7


def test_movable_joints_past_the_tip_are_locked_and_lumped():
    xml = fixture('gripper.urdf')
    parameters, notes = parameters_from_urdf(xml, tip_link='hand')
    assert parameters['joints'] == ['rail', 'shoulder', 'wrist']
    assert parameters['wrist']['mass'] == pytest.approx(0.8 + 0.05 + 0.05 + 0.15, rel=1e-15)
    locked = next(note for note in notes if 'locked' in note)
    assert 'left_finger_joint (prismatic)' in locked
    assert 'right_finger_joint (prismatic, mimics left_finger_joint, at 0.01)' in locked
    assert 'camera_tilt (revolute)' in locked
    # The mimic offset matters: locked at 0 instead, Pinocchio disagrees.
    model = model_from_urdf(xml, tip_link='hand', gravity=GRAVITY)
    with pytest.raises(AssertionError):
        assert_matches_pinocchio(model, pinocchio_model(xml, model.joint_names, GRAVITY),
                                 states=3)


def test_base_below_the_root_ignores_the_links_above():
    parameters, notes = parameters_from_urdf(fixture('gripper.urdf'), base_link='arm_base',
                                             tip_link='hand')
    assert parameters['joints'] == ['shoulder', 'wrist']
    assert parameters['shoulder']['origin_xyz'] == [0.0, 0.0, 0.0]
    assert any('2 links outside the subtree of base link arm_base' in note for note in notes)


def test_effort_limits():
    xml = fixture('effort_limits.urdf')
    parameters, _ = parameters_from_urdf(xml)
    assert parameters['limited']['effort_limit'] == 120.0
    assert 'effort_limit' not in parameters['unlimited']    # no <limit>
    assert 'effort_limit' not in parameters['zero_effort']  # effort="0" means no limit
    assert parameters['small']['effort_limit'] == 7.5
    model = model_from_urdf(xml)
    np.testing.assert_array_equal(model.effort_limits, [120.0, math.inf, math.inf, 7.5])
    reference = pin.buildModelFromXML(xml)
    finite = np.isfinite(model.effort_limits)
    np.testing.assert_array_equal(model.effort_limits[finite], reference.effortLimit[finite])


def test_bytes_with_an_encoding_declaration():
    xml = fixture('joint_rpy.urdf').replace('<?xml version="1.0"?>',
                                            '<?xml version="1.0" encoding="UTF-8"?>')
    assert parameters_from_urdf(xml.encode('utf-8')) == parameters_from_urdf(xml)


@pytest.mark.parametrize('rpy', [
    (0.3, -0.2, 0.9), (-0.4, math.pi / 2, 0.25), (1.0, -math.pi / 2, -2.0),
    (2.5, -0.6, -2.8), (0.0, math.pi / 2 - 1e-9, 0.5), (math.pi, 0.0, -math.pi),
])
def test_matrix_to_rpy_reproduces_the_matrix(rpy):
    rotation = rpy_to_matrix(rpy)
    np.testing.assert_allclose(rpy_to_matrix(matrix_to_rpy(rotation)), rotation, rtol=0,
                               atol=4e-16)


def test_matrix_to_rpy_on_random_rotations():
    rng = np.random.default_rng(7)
    for _ in range(200):
        rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        rotation *= np.sign(np.linalg.det(rotation))
        np.testing.assert_allclose(rpy_to_matrix(matrix_to_rpy(rotation)), rotation, rtol=0,
                                   atol=1e-15)


# --- errors ---------------------------------------------------------------------------------

INERTIA = '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'


def link(name, mass='1.0', inertia=INERTIA, extra=''):
    if mass is None:
        return f'<link name="{name}"/>'
    return (f'<link name="{name}"><inertial>{extra}<mass value="{mass}"/>{inertia}</inertial>'
            '</link>')


def joint(name, parent, child, kind='revolute', body='<axis xyz="0 0 1"/>'):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{body}</joint>')


def robot(*elements):
    return '<robot name="test">' + ''.join(elements) + '</robot>'


ARM = (link('base', None), link('a'), link('b'), joint('j1', 'base', 'a'), joint('j2', 'a', 'b'))

ERRORS = [
    ('malformed', '<robot name="r"><link name="a"></robot>', {},
     'robot.urdf: not well-formed XML: mismatched tag: line 1, column'),
    ('not_a_robot', '<sdf version="1.6"/>', {},
     'robot.urdf: root element is <sdf>, expected <robot>'),
    ('xacro', '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">'
              '<xacro:property name="l" value="1"/><link name="a"/></robot>', {},
     'robot.urdf: contains xacro elements: run xacro on it first'),
    ('missing_link', robot(link('base', None), joint('elbow', 'base', 'ghost')), {},
     "robot.urdf: joint 'elbow': child link 'ghost' is not defined"),
    ('missing_parent_element', robot(link('a'), link('b'),
                                     '<joint name="j" type="fixed"><child link="b"/></joint>'),
     {}, "robot.urdf: joint 'j': missing <parent>"),
    ('duplicate_link', robot(link('a'), link('a')), {}, "robot.urdf: link 'a': defined twice"),
    ('several_parents', robot(*ARM, link('c'), joint('j3', 'c', 'b')), {},
     "robot.urdf: link 'b': has several parent joints ('j2', 'j3')"),
    ('loop', robot(link('base'), link('a'), link('b'), joint('j1', 'a', 'b'),
                   joint('j2', 'b', 'a')), {},
     'robot.urdf: the joints form a loop through links a, b (not connected to the root link '
     "'base')"),
    ('loop_without_root', robot(link('a'), link('b'), joint('j1', 'a', 'b'),
                                joint('j2', 'b', 'a')), {},
     'robot.urdf: every link has a parent joint, so the joints form a loop'),
    ('several_roots', robot(*ARM, link('stray')), {},
     'robot.urdf: several root links (links without a parent joint): base, stray'),
    ('mimic_in_chain', robot(*ARM[:4], joint('j2', 'a', 'b', body='<mimic joint="j1"/>')), {},
     "robot.urdf: joint 'j2': mimics joint 'j1': a mimic joint cannot be in the chain"),
    ('mimic_of_chain_joint', robot(*ARM, link('c'), link('d'), joint('g1', 'b', 'c'),
                                   joint('g2', 'b', 'd', body='<mimic joint="j2"/>')),
     {'tip_link': 'b'},
     "robot.urdf: joint 'g2': mimics chain joint 'j2': a locked joint cannot follow a moving"),
    ('mimic_loop', robot(*ARM, link('c'), link('d'),
                         joint('g1', 'b', 'c', body='<mimic joint="g2"/>'),
                         joint('g2', 'b', 'd', body='<mimic joint="g1"/>')), {'tip_link': 'b'},
     "robot.urdf: joint 'g2': mimic joints follow each other in a loop"),
    ('mimic_unknown', robot(*ARM[:4], joint('j2', 'a', 'b', body='<mimic joint="nope"/>')), {},
     "robot.urdf: joint 'j2': mimic: joint 'nope' is not defined"),
    ('floating', robot(*ARM[:4], joint('free', 'a', 'b', kind='floating', body='')), {},
     "robot.urdf: joint 'free': a floating joint cannot be in the chain"),
    ('planar', robot(*ARM[:4], joint('flat', 'a', 'b', kind='planar')), {},
     "robot.urdf: joint 'flat': a planar joint cannot be in the chain"),
    ('unknown_type', robot(*ARM[:4], joint('j2', 'a', 'b', kind='ball')), {},
     "robot.urdf: joint 'j2': type: must be one of revolute, continuous, prismatic, fixed, "
     "floating, planar, got 'ball'"),
    ('ambiguous_tip', robot(*ARM, link('left'), link('right'), joint('gl', 'b', 'left'),
                            joint('gr', 'b', 'right')), {},
     "robot.urdf: the tree has several movable paths below link 'base', branching at link "
     "'b'; choose the tip link (urdf_to_params --tip LINK, or the node's tip_link parameter): "
     "one of left, right, or 'b' or a link above it"),
    ('no_movable_joint', robot(link('base'), link('a'), joint('j', 'base', 'a', kind='fixed')),
     {}, "robot.urdf: no movable joint below base link 'base'"),
    ('nan_origin', robot(*ARM[:3], joint('j1', 'base', 'a', body='<origin xyz="0 nan 0"/>'),
                         ARM[4]), {},
     "robot.urdf: joint 'j1': origin xyz: must be finite, got '0 nan 0'"),
    ('inf_mass', robot(link('base', None), link('a', mass='inf'), link('b'), *ARM[3:]), {},
     "robot.urdf: link 'a': inertial mass value: must be finite, got 'inf'"),
    ('inf_inertia', robot(link('base', None), link('b'), *ARM[3:], link(
        'a', inertia=INERTIA.replace('izz="0.01"', 'izz="-inf"'))), {},
     "robot.urdf: link 'a': inertial inertia izz: must be finite, got '-inf'"),
    ('bad_rpy', robot(*ARM[:3], joint('elbow', 'base', 'a', body='<origin rpy="a b"/>'),
                      joint('j2', 'a', 'b')), {},
     "robot.urdf: joint 'elbow': origin rpy: expected 3 numbers, got 'a b'"),
    ('bad_mass', robot(link('base', None), link('a', mass='heavy'), link('b'), *ARM[3:]), {},
     "robot.urdf: link 'a': inertial mass value: expected a number, got 'heavy'"),
    ('negative_mass', robot(link('base', None), link('a', mass='-1'), link('b'), *ARM[3:]), {},
     "robot.urdf: link 'a': inertial mass value: must be >= 0, got -1.0"),
    ('missing_inertia_key', robot(link('base', None), link('b'), *ARM[3:], link(
        'a', inertia='<inertia ixx="1" iyy="1" izz="1"/>')), {},
     "robot.urdf: link 'a': inertial inertia: missing the ixy attribute"),
    ('not_psd', robot(link('base', None), link('b'), *ARM[3:], link(
        'a', inertia='<inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>')), {},
     "robot.urdf: link 'a': inertial inertia: must be positive semi-definite"),
    ('massless_with_inertia', robot(link('base', None), link('a', mass='0'), link('b'),
                                    *ARM[3:]), {},
     "robot.urdf: joint 'j1': its body (link 'a' and the links fixed to it) has mass 0 but a "
     'non-zero inertia'),
    ('zero_axis', robot(*ARM[:4], joint('j2', 'a', 'b', body='<axis xyz="0 0 0"/>')), {},
     "robot.urdf: joint 'j2': axis xyz: must be a non-zero vector, got '0 0 0'"),
    ('negative_effort', robot(*ARM[:4], joint('j2', 'a', 'b', body='<limit effort="-5"/>')), {},
     "robot.urdf: joint 'j2': limit effort: must be >= 0, got -5.0"),
    ('joint_name', robot(*ARM[:4], joint('j-2', 'a', 'b')), {},
     "robot.urdf: joint 'j-2': a chain joint name must be letters, digits and underscores"),
    ('unknown_base', robot(*ARM), {'base_link': 'nope'},
     "robot.urdf: base link 'nope': no such link (links: base, a, b)"),
    ('unknown_tip', robot(*ARM), {'tip_link': 'nope'},
     "robot.urdf: tip link 'nope': no such link (links: base, a, b)"),
    ('tip_not_below_base', robot(*ARM), {'base_link': 'b', 'tip_link': 'a'},
     "robot.urdf: tip link 'a' is not below base link 'b'"),
    ('tip_is_base', robot(*ARM), {'base_link': 'a', 'tip_link': 'a'},
     "robot.urdf: tip link 'a' is the base link: the chain is empty"),
    ('gravity', robot(*ARM), {'gravity': (0.0, math.nan, -9.81)},
     'robot.urdf: gravity: must be finite, got nan'),
]


@pytest.mark.parametrize('xml, options, message', [
    pytest.param(xml, options, message, id=name) for name, xml, options, message in ERRORS])
def test_errors_name_the_source_and_the_element(xml, options, message):
    with pytest.raises(ConfigError) as raised:
        parameters_from_urdf(xml, source='robot.urdf', **options)
    assert str(raised.value).startswith(message), str(raised.value)


def test_model_validation_errors_name_the_source():
    # Checks that only the model knows (reserved names) come through model_from_parameters.
    xml = robot(link('base', None), link('a'), joint('gravity', 'base', 'a'))
    with pytest.raises(ConfigError, match=r"^robot\.urdf: joints: 'gravity' is a reserved"):
        model_from_urdf(xml, source='robot.urdf')


def test_a_long_mimic_chain_past_the_tip_is_locked_without_recursion():
    # 2000 fingers past the tip, each mimicking the one before with offset 0.001: the last is
    # locked at 1.999 (a recursive lookup would exceed Python's recursion limit here).
    count = 2000
    elements = list(ARM) + [link('f0'), joint('g0', 'b', 'f0')]
    for index in range(1, count):
        elements += [link(f'f{index}'),
                     joint(f'g{index}', 'b', f'f{index}',
                           body=f'<axis xyz="0 0 1"/><mimic joint="g{index - 1}" '
                                'multiplier="1" offset="0.001"/>')]
    _, notes = parameters_from_urdf(robot(*elements), tip_link='b', source='robot.urdf')
    found = re.search(rf'g{count - 1} \(revolute, mimics g{count - 2}, at ([0-9.]+)\)',
                      '\n'.join(notes))
    assert found and float(found.group(1)) == pytest.approx(1.999, abs=1e-9)


BAD_INERTIA = '<inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>'


def test_bodies_that_never_enter_the_model_are_not_checked():
    # A mobile manipulator's CAD-exported sensor and wheel links: not positive semi-definite,
    # or not even numbers, but fixed to the base or outside the chain's subtree.
    xml = robot(link('world', None), link('base', None), link('lidar', inertia=BAD_INERTIA),
                link('wheel', mass='heavy'), link('a'), link('b'),
                joint('world_to_base', 'world', 'base', kind='fixed'),
                joint('lidar_mount', 'base', 'lidar', kind='fixed'),
                joint('wheel_axle', 'world', 'wheel', kind='continuous'),
                joint('j1', 'base', 'a'), joint('j2', 'a', 'b'))
    model, notes = convert_urdf(xml, base_link='base', source='robot.urdf')
    assert model.joint_names == ('j1', 'j2')
    text = '\n'.join(notes)
    assert 'bodies fixed to the base, no effect on the efforts: lidar' in text
    assert 'not read or checked' in text
    assert '2 links outside the subtree of base link base are ignored' in text
    # The same body carried by a chain joint is checked.
    carried = xml.replace('joint name="lidar_mount" type="fixed"><parent link="base"/>',
                          'joint name="lidar_mount" type="fixed"><parent link="b"/>')
    with pytest.raises(ConfigError, match="link 'lidar': inertial inertia: must be positive"):
        convert_urdf(carried, base_link='base', source='robot.urdf')


def test_the_shipped_planar_urdf_is_the_shipped_planar_robot():
    from inverse_dynamics import load_model, model_to_parameters

    xml = (FIXTURES.parent.parent / 'config' / 'planar_2r.urdf').read_text(encoding='utf-8')
    converted = model_from_urdf(xml, gravity=(0.0, -9.81, 0.0))
    shipped = load_model(FIXTURES.parent.parent / 'config' / 'planar_2r.yaml')
    assert model_to_parameters(converted) == model_to_parameters(shipped)


def test_friction_armature_and_link_frames_come_from_the_urdf():
    from inverse_dynamics.mathematics.model import make_payload, with_payload

    xml = fixture('drives.urdf')
    model, notes = convert_urdf(xml, source='drives.urdf')
    shoulder, elbow = model.joints
    assert (shoulder.viscous_friction, shoulder.coulomb_friction) == (0.8, 1.5)
    assert (elbow.viscous_friction, elbow.coulomb_friction) == (0.3, 0.0)
    assert shoulder.armature == pytest.approx(0.00002 * 100 ** 2, rel=1e-15)
    assert elbow.armature == 0.0  # mechanicalReduction alone gives no rotor inertia
    text = '\n'.join(notes)
    assert ('friction from <dynamics>: damping -> friction.viscous, friction -> '
            'friction.coulomb, for shoulder, elbow') in text
    assert ('armature = drake:rotor_inertia x drake:gear_ratio^2 of the <transmission> of '
            'shoulder') in text
    # Against Pinocchio, which reads <dynamics> but not Drake's rotor inertia: set it there.
    reference = pinocchio_model(xml, model.joint_names, GRAVITY)
    reference.armature = np.array([0.2, 0.0])
    assert_matches_pinocchio(model_from_urdf(xml, gravity=GRAVITY), reference, states=5)
    without, notes = convert_urdf(xml, friction=False)
    assert all(joint.viscous_friction == joint.coulomb_friction == 0.0
               for joint in without.joints)
    assert '<dynamics> friction of shoulder, elbow left out (--no-friction)' in notes
    # tool0 is folded into elbow: a payload given there is the same body in elbow's frame.
    at_tool = make_payload(model, 1.5, (0.0, 0.0, 0.05), np.diag([0.01, 0.02, 0.03]), 'tool0')
    rotation = rpy_to_matrix((0.0, math.pi / 2, 0.0))
    in_elbow = make_payload(model, 1.5, rotation @ [0.0, 0.0, 0.05] + [0.4, 0.0, 0.0],
                            rotation @ np.diag([0.01, 0.02, 0.03]) @ rotation.T, 'elbow')
    assert (at_tool.joint, at_tool.frame, in_elbow.joint) == (1, 'tool0', 1)
    np.testing.assert_allclose(at_tool.com, in_elbow.com, atol=1e-15)
    np.testing.assert_allclose(at_tool.inertia, in_elbow.inertia, atol=1e-15)
    q, qd, qdd = np.array([0.3, -0.7]), np.array([0.5, 1.0]), np.array([1.0, -2.0])
    np.testing.assert_allclose(inverse_dynamics(with_payload(model, at_tool), q, qd, qdd),
                               inverse_dynamics(with_payload(model, in_elbow), q, qd, qdd),
                               atol=1e-12)
    with pytest.raises(ConfigError, match="payload.joint: 'base' is not a joint or link"):
        make_payload(model, 1.0, frame='base')


def test_bad_drive_elements_name_the_element():
    xml = fixture('drives.urdf')
    with pytest.raises(ConfigError, match="joint 'elbow': dynamics damping: must be >= 0"):
        convert_urdf(xml.replace('damping="0.3"', 'damping="-0.3"'), source='drives.urdf')
    with pytest.raises(ConfigError, match="transmission 'shoulder_transmission': "
                                          'drake:rotor_inertia value: expected a number'):
        convert_urdf(xml.replace('value="0.00002"', 'value="light"'), source='drives.urdf')
