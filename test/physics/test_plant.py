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
The simulated arm in process: its MJCF, the padding, friction, saturation, noise, poses, pushes.

References: the package's own dynamics on the same model (forward dynamics as
M^-1 (tau - inverse_dynamics(q, qd, 0))), closed forms (the creep velocity of tanh friction),
and the package's forward kinematics. Bad arguments: one table, each with its message.
"""

import dataclasses
import math
from xml.etree import ElementTree

from chains import chain_model, joint
from inverse_dynamics import load_model
from inverse_dynamics.mathematics.dynamics import inverse_dynamics, mass_matrix, tip_jacobian
from inverse_dynamics.mathematics.kinematics import forward_kinematics
from inverse_dynamics.mathematics.model import ConfigError
from inverse_dynamics.robot_files.urdf import model_from_urdf
import numpy as np
import pytest
from support import CONFIG, URDF_FIXTURES

mujoco = pytest.importorskip('mujoco')

from inverse_dynamics.plant import SimulatedArm, simulation_model  # noqa: E402, I100

SEED = CONFIG / 'seed_robot.yaml'
Q0 = np.array([0.3, -0.5, 0.1, 0.4, -0.2, 0.7])


def seed_model():
    return load_model(SEED)


def urdf_model(name, **arguments):
    return model_from_urdf((URDF_FIXTURES / name).read_text('utf-8'), source=name, **arguments)


def forward(model, q, qd, tau, wrench_efforts=0.0):
    """Return the package's forward dynamics: M^-1 (tau + J^T w - C qd - g - friction)."""
    bias = inverse_dynamics(model, q, qd, np.zeros(model.dof))
    return np.linalg.solve(mass_matrix(model, q), np.asarray(tau) + wrench_efforts - bias)


# --- the MJCF ---------------------------------------------------------------------------------

def test_mjcf_names_limits_and_friction_modes():
    model = urdf_model('drives.urdf')
    for mode, damping, frictionloss in (('model', None, None), ('none', None, None),
                                        ('mujoco', ['0.8', '0.3'], ['1.5', '0.0'])):
        root = ElementTree.fromstring(simulation_model(model, friction=mode).xml)
        joints = root.findall('.//joint')
        assert [element.get('name') for element in joints] == ['shoulder', 'elbow']
        assert [element.get('damping') for element in joints] == (damping or [None, None])
        assert [element.get('frictionloss') for element in joints] == (
            frictionloss or [None, None])
        motors = root.findall('./actuator/motor')
        assert [motor.get('joint') for motor in motors] == ['shoulder', 'elbow']
        assert [motor.get('ctrlrange') for motor in motors] == ['-80.0 80.0', '-40.0 40.0']
    armature = [element.get('armature') for element in root.findall('.//joint')]
    assert float(armature[0]) == pytest.approx(0.00002 * 100 ** 2, rel=1e-12)
    assert mujoco.MjModel.from_xml_string(simulation_model(model).xml).nu == 2


def test_payload_is_a_jointless_child_body():
    model = load_model(CONFIG / 'seed_robot.yaml')
    from inverse_dynamics.mathematics.model import make_payload, with_payload
    model = with_payload(model, make_payload(model, 2.0, (0.0, 0.05, -0.1), np.eye(3) * 1e-3,
                                             'joint4'))
    root = ElementTree.fromstring(simulation_model(model).xml)
    payload = root.find(".//body[@name='joint4']/body[@name='payload']")
    assert payload is not None and payload.find('joint') is None
    assert payload.find('inertial').get('mass') == '2.0'
    # the next link's body is the payload's sibling, and the plant finds it by name
    assert root.find(".//body[@name='joint4']/body[@name='joint5']") is not None
    arm = SimulatedArm(model, initial_positions=Q0)
    rotation, origin = arm.link_pose('joint6')
    np.testing.assert_allclose(origin, forward_kinematics(model, Q0).origins[5], atol=1e-15)


def test_seed_robot_padding_says_it_leaves_m_c_g_unchanged():
    simulation = simulation_model(seed_model())
    assert len(simulation.warnings) == 1
    warning = simulation.warnings[0]
    assert 'joint1: principal moments raised by up to 0.005 kg m^2' in warning
    assert 'M (and so C) is unchanged' in warning and 'g is unchanged' in warning
    for original, padded in zip(seed_model().joints, simulation.model.joints):
        assert padded.inertia[2, 2] == original.inertia[2, 2]
        assert padded.inertia[0, 0] + padded.inertia[1, 1] >= padded.inertia[2, 2]


def test_padding_that_changes_m_says_by_how_much():
    # An Izz-only link turned about x: its padded Ixx enters M.
    model = chain_model([joint('revolute', (0, 0, 1), 1.0, (0.1, 0, 0), (0, 0, 0, 0, 0, 0.02)),
                         joint('revolute', (1, 0, 0), 1.0, (0, 0.1, 0), (0, 0, 0, 0, 0, 0.02),
                               xyz=(0.3, 0, 0))])
    warning, = simulation_model(model).warnings
    assert 'M (and so C) is changed by up to 0.01 kg m^2' in warning
    assert 'g is unchanged' in warning


def test_massless_links_get_a_floor_and_round_off_is_silent():
    warning, = simulation_model(urdf_model('massless.urdf')).warnings
    assert 'j2: principal moments raised by up to 1e-12 kg m^2, mass 0 -> 1e-12 kg' in warning
    assert 'j3:' in warning and 'j1:' not in warning
    # prismatic.urdf's slider is a plate on the triangle's edge (A + B = C): round-off only
    simulation = simulation_model(urdf_model('prismatic.urdf'))
    assert simulation.warnings == ()
    mujoco.MjModel.from_xml_string(simulation.xml)


# --- stepping ---------------------------------------------------------------------------------

def test_acceleration_is_the_package_forward_dynamics_with_its_friction():
    model = urdf_model('drives.urdf', gravity=(0.8, -1.7, -9.6))
    arm = SimulatedArm(model, friction='model')
    generator = np.random.default_rng(3)
    for _ in range(10):
        q, qd, tau = generator.uniform(-2.0, 2.0, (3, model.dof))
        arm.set_state(q, qd)
        np.testing.assert_allclose(arm.acceleration(tau), forward(model, q, qd, tau),
                                   rtol=0, atol=1e-9)


def test_tanh_friction_creeps_at_its_closed_form_velocity_and_mujoco_friction_does_not():
    # Half the Coulomb friction, no gravity: tanh friction lets the shoulder creep at
    # qd with viscous qd + coulomb tanh(qd / s) = tau; MuJoCo's dry friction is a different law.
    model = urdf_model('drives.urdf', gravity=(0.0, 0.0, 0.0))
    shoulder = model.joints[0]
    tau = 0.5 * shoulder.coulomb_friction
    low, high = 0.0, 1.0
    for _ in range(200):  # bisection of the monotonic friction law
        middle = (low + high) / 2
        force = (shoulder.viscous_friction * middle
                 + shoulder.coulomb_friction * math.tanh(middle / shoulder.smoothing_velocity))
        low, high = (middle, high) if force < tau else (low, middle)
    creep = low
    velocities = {}
    for mode in ('model', 'mujoco', 'none'):
        arm = SimulatedArm(model, friction=mode)
        arm.run(lambda _: [tau, 0.0], 1.0)
        velocities[mode] = arm.velocity[0]
    assert velocities['model'] == pytest.approx(creep, rel=1e-3)
    assert abs(velocities['mujoco'] - creep) > 0.5 * creep
    assert velocities['none'] > 100 * creep


def test_efforts_are_saturated_at_the_limits():
    model = load_model(CONFIG / 'planar_2r.yaml')
    arm = SimulatedArm(model)
    applied = arm.step([1000.0, -1000.0])
    np.testing.assert_array_equal(applied, [60.0, -30.0])
    np.testing.assert_array_equal(arm.effort, [60.0, -30.0])
    arm.set_state([0.2, 0.4])
    np.testing.assert_allclose(arm.acceleration([1000.0, -1000.0]),
                               forward(model, [0.2, 0.4], [0.0, 0.0], [60.0, -30.0]),
                               rtol=0, atol=1e-9)


def test_measure_adds_seeded_gaussian_noise_per_field():
    model = seed_model()
    exact = SimulatedArm(model, initial_positions=Q0).measure()
    np.testing.assert_array_equal(exact.position, Q0)
    assert not exact.velocity.any() and not exact.effort.any()
    levels = (1e-3, 1e-2, 0.1)
    arm = SimulatedArm(model, initial_positions=Q0, noise=levels, seed=7)
    samples = [arm.measure() for _ in range(4000)]
    for field, level in zip(('position', 'velocity', 'effort'), levels):
        values = np.array([getattr(sample, field) for sample in samples])
        offsets = values - (Q0 if field == 'position' else 0.0)
        assert np.std(offsets) == pytest.approx(level, rel=0.05)
        assert abs(np.mean(offsets)) < 5 * level / math.sqrt(offsets.size)
    np.testing.assert_array_equal(arm.position, Q0)  # the state itself has no noise
    again = SimulatedArm(model, initial_positions=Q0, noise=levels, seed=7)
    np.testing.assert_array_equal(again.measure().position, samples[0].position)


def test_link_poses_are_recomputed_after_a_step():
    model = seed_model()
    arm = SimulatedArm(model, initial_positions=Q0, friction='none')
    arm.set_state(Q0, [3.0, -2.0, 0.5, 4.0, 1.0, -3.0])
    arm.step(None)  # moving fast: MuJoCo's last RK4 stage is not the new state
    stale = arm.mj_data.xpos[arm.mj_model.nbody - 1].copy()
    rotation, origin = arm.link_pose('joint6')
    kinematics = forward_kinematics(model, arm.position)
    np.testing.assert_allclose(origin, kinematics.origins[5], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rotation, kinematics.rotations[5], rtol=0, atol=1e-12)
    assert np.abs(stale - kinematics.origins[5]).max() > 1e-9


def test_urdf_link_pose_includes_its_fixed_offset():
    model = urdf_model('drives.urdf')
    arm = SimulatedArm(model, initial_positions=[0.4, -0.7])
    rotation, origin = arm.link_pose('tool0')
    kinematics = forward_kinematics(model, [0.4, -0.7])
    frame = model.frames['tool0']
    np.testing.assert_allclose(origin, kinematics.origins[1]
                               + kinematics.rotations[1] @ frame.translation, atol=1e-15)
    np.testing.assert_allclose(rotation, kinematics.rotations[1] @ frame.rotation, atol=1e-15)


@pytest.mark.parametrize('axes', ['base', 'link'])
def test_a_wrench_on_the_tip_adds_j_transpose_w(axes):
    model = seed_model()
    arm = SimulatedArm(model, initial_positions=Q0)
    wrench = np.array([1.0, -2.0, 0.5, 0.1, 0.2, -0.3])
    tau = inverse_dynamics(model, Q0, np.zeros(6), np.zeros(6))
    arm.set_wrench('joint6', wrench[:3], wrench[3:], axes=axes)
    jacobian = tip_jacobian(model, Q0, 'base' if axes == 'base' else 'tip')
    np.testing.assert_allclose(arm.acceleration(tau),
                               forward(model, Q0, np.zeros(6), tau, jacobian.T @ wrench),
                               rtol=0, atol=1e-9)
    arm.clear_wrench()
    np.testing.assert_allclose(arm.acceleration(tau), np.zeros(6), atol=1e-12)


def test_a_wrench_on_a_middle_link_moves_the_joints_up_to_it():
    model = seed_model()
    arm = SimulatedArm(model, initial_positions=Q0)
    force = np.array([0.0, 3.0, 0.0])
    tau = inverse_dynamics(model, Q0, np.zeros(6), np.zeros(6))
    arm.set_wrench('joint2', force, axes='base')
    upper = dataclasses.replace(model, joints=model.joints[:2], payload=None)
    efforts = np.zeros(6)
    efforts[:2] = tip_jacobian(upper, Q0[:2])[:3].T @ force
    assert efforts[:2].any()
    np.testing.assert_allclose(arm.acceleration(tau), forward(model, Q0, np.zeros(6), tau,
                                                              efforts), rtol=0, atol=1e-9)


def test_a_push_on_a_urdf_link_acts_at_its_origin():
    model = urdf_model('drives.urdf', gravity=(0.0, 0.0, 0.0))
    q = np.array([0.4, -0.7])
    arm = SimulatedArm(model, initial_positions=q, friction='none')
    force = np.array([0.0, 0.0, 5.0])  # along the tool's z axis, 0.4 m beyond the elbow link
    arm.set_wrench('tool0', force, axes='link')
    kinematics = forward_kinematics(model, q)
    frame = model.frames['tool0']
    lever = kinematics.rotations[1] @ frame.translation
    in_base = kinematics.rotations[1] @ frame.rotation @ force
    jacobian = tip_jacobian(model, q)
    point = jacobian[:3] - np.cross(lever, jacobian[3:].T).T  # v_p = v + w x r
    expected = np.linalg.solve(mass_matrix(model, q), point.T @ in_base)
    np.testing.assert_allclose(arm.acceleration(), expected, rtol=0, atol=1e-9)


BAD_ARGUMENTS = [
    (lambda: simulation_model(seed_model(), friction='tanh'),
     ConfigError, 'friction: must be one of model, mujoco, none'),
    (lambda: simulation_model(seed_model(), integrator='rk4'),
     ConfigError, 'integrator: must be one of RK4, Euler, implicitfast'),
    (lambda: simulation_model(seed_model(), timestep=0.0), ConfigError, 'timestep: must be'),
    (lambda: simulation_model(seed_model(), timestep=float('nan')), ConfigError, 'timestep:'),
    (lambda: simulation_model(seed_model(), timestep=True), ConfigError, 'timestep:'),
    (lambda: SimulatedArm(seed_model(), initial_positions=[0.0] * 5),
     ValueError, 'position: expected 6 values for joints joint1'),
    (lambda: SimulatedArm(seed_model(), noise=(0.1, -1.0, 0.0)),
     ConfigError, 'noise: must be three standard deviations >= 0'),
    (lambda: SimulatedArm(seed_model(), noise=(0.1, 0.1)), ConfigError, 'noise:'),
    (lambda: SimulatedArm(seed_model()).step([1.0] * 7), ValueError, 'effort: expected 6'),
    (lambda: SimulatedArm(seed_model()).step([float('nan')] * 6),
     ValueError, 'effort: must be finite'),
    (lambda: SimulatedArm(seed_model()).step([0.0] * 5 + [-2e9]),
     ValueError, 'effort: must be at most 1e+09 in magnitude'),
    (lambda: SimulatedArm(seed_model()).set_state(Q0, [0.0, 1.0]),
     ValueError, 'velocity: expected 6'),
    (lambda: SimulatedArm(seed_model()).set_wrench('tool0', (1, 0, 0)),
     ValueError, "link: 'tool0' is not a link of the chain that moves (one of joint1"),
    (lambda: SimulatedArm(seed_model()).set_wrench('base', (1, 0, 0)),
     ValueError, "link: 'base' is not a link of the chain that moves"),
    (lambda: SimulatedArm(seed_model()).set_wrench('joint6', (1, 0)),
     ValueError, 'force, torque: must be 3 finite numbers each'),
    (lambda: SimulatedArm(seed_model()).set_wrench('joint6', (1, 0, math.inf)),
     ValueError, 'force, torque: must be 3 finite numbers each'),
    (lambda: SimulatedArm(seed_model()).set_wrench('joint6', (1, 0, 0), axes='world'),
     ValueError, 'axes: must be one of link, base'),
    (lambda: SimulatedArm(seed_model()).link_pose('hand'), ValueError, "link: 'hand'"),
]


@pytest.mark.parametrize('call, error, message', BAD_ARGUMENTS,
                         ids=[str(index) for index in range(len(BAD_ARGUMENTS))])
def test_bad_arguments_name_themselves(call, error, message):
    with pytest.raises(error) as raised:
        call()
    assert message in str(raised.value)
    assert '\n' not in str(raised.value)
