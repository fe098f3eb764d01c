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
The loop the README closes, with the plant: the node's effort_commands around a PD.

The node's step (:class:`~inverse_dynamics.node.joint_step.JointStep`, the per-message
computation of the running node, without DDS) turns each measured joint state of the simulated
seed arm (1 kHz, RK4) into ``effort_commands``; a PD in the test adds its efforts, holding the
arm 0.1 rad away from where it was released.

- The counter-example: with the measured acceleration's M qdd in the command (the old default,
  now ``command_measured_acceleration``), the command is positive feedback on acceleration. It
  cancels the arm's inertia, and with the PD the loop diverges: with the exact masses and with
  a plant 5 % lighter than the model. Without any PD, a plant 1 % lighter diverges too.
- The shipped defaults (C qd + g + friction in the command) with the plant's masses and
  inertias off by +-5 %: the error stays bounded and the arm settles, at the offset the
  gravity error leaves against the PD.
"""

import array
import dataclasses
from types import SimpleNamespace

from inverse_dynamics import load_model, mass_matrix
from inverse_dynamics.mathematics.differentiation import Differentiator
from inverse_dynamics.node.configuration import check_options
from inverse_dynamics.node.joint_step import JointStep
import numpy as np
import pytest
from support import CONFIG

pytest.importorskip('mujoco')

from inverse_dynamics.plant import SimulatedArm, UnstableSimulation  # noqa: E402, I100

MODEL = load_model(CONFIG / 'seed_robot.yaml')
Q0 = np.array([0.3, -0.5, 0.1, 0.4, -0.2, 0.7])
TARGET = Q0 + 0.1
SECONDS = 5.0
BANDWIDTH = 10.0  # [rad/s] of the test's PD, gains scaled by M(q0)
DIVERGED = 10.0  # [rad | m] an error beyond this is a lost arm


def scaled(model, factor: float):
    """Return ``model`` with every link's mass and inertia times ``factor``."""
    joints = tuple(dataclasses.replace(joint, mass=joint.mass * factor,
                                       inertia=joint.inertia * factor)
                   for joint in model.joints)
    return dataclasses.replace(model, joints=joints)


def message(arm: SimulatedArm, stamp_ns: int):
    """Return the arm's joint state as the node reads a sensor_msgs/JointState."""
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return SimpleNamespace(name=list(arm.joint_names), position=array.array('d', arm.position),
                           velocity=array.array('d', arm.velocity), effort=array.array('d'),
                           header=SimpleNamespace(stamp=SimpleNamespace(sec=sec,
                                                                        nanosec=nanosec)))


def run(plant_factor: float, with_pd: bool, **options):
    """
    Close the loop for SECONDS: the node's effort_commands (+ the PD) drive the plant.

    :return: (errors |q - target| per step, velocities per step), shorter if the arm diverged.
    """
    checked = check_options(options, 'test')
    buffers = [array.array('d', bytes(8 * MODEL.dof)) for _ in range(4)]
    step = JointStep(MODEL, checked, *buffers)
    command = np.frombuffer(buffers[3], dtype=np.float64)
    differentiator = Differentiator(MODEL.dof, checked['acceleration_filter_hz'],
                                    checked['max_stamp_gap'])
    arm = SimulatedArm(scaled(MODEL, plant_factor), initial_positions=Q0)
    mass = mass_matrix(MODEL, Q0)
    stiffness, damping = BANDWIDTH ** 2 * mass, 2.0 * BANDWIDTH * mass
    target = TARGET if with_pd else Q0
    errors, velocities = [], []
    for index in range(int(round(SECONDS / arm.timestep))):
        assert step.compute(message(arm, index * 1_000_000), differentiator) is None
        effort = command.copy()
        if with_pd:
            effort += stiffness @ (target - arm.position) - damping @ arm.velocity
        try:
            arm.step(effort)
        except UnstableSimulation:
            errors.append(np.inf)
            break
        error = float(np.abs(arm.position - target).max())
        errors.append(error)
        velocities.append(float(np.abs(arm.velocity).max()))
        if error > DIVERGED:
            break
    return np.array(errors), np.array(velocities)


@pytest.mark.parametrize('factor', [1.0, 0.95], ids=['exact', '5% lighter'])
def test_pd_with_the_measured_acceleration_in_the_command_diverges(factor):
    errors, _ = run(factor, with_pd=True, command_measured_acceleration=True)
    print(f'plant x{factor}: measured M qdd in the command, with the PD: the error reaches '
          f'{errors.max():.3g} after {len(errors)} ms')
    assert errors.max() > DIVERGED
    # the same PD with the shipped defaults holds the same plant
    safe, _ = run(factor, with_pd=True)
    assert len(safe) == int(SECONDS * 1000) and safe.max() <= 0.1 + 1e-9


def test_without_a_pd_a_plant_1_percent_lighter_diverges_with_the_old_default():
    old, _ = run(0.99, with_pd=False, command_measured_acceleration=True)
    safe, _ = run(0.99, with_pd=False)
    print(f'plant 1% lighter, no PD: the old default passes {DIVERGED:g} rad after '
          f'{len(old)} ms; the shipped defaults sag by {safe.max():.3g} rad in 5 s')
    assert old.max() > DIVERGED
    assert safe.max() < DIVERGED  # gravity compensation alone only sags


@pytest.mark.parametrize('factor', [0.95, 1.05], ids=['5% lighter', '5% heavier'])
def test_pd_with_the_shipped_defaults_is_bounded_and_settles(factor):
    errors, velocities = run(factor, with_pd=True)
    last = errors[-500:]
    print(f'plant x{factor}: shipped defaults with the PD: largest error {errors.max():.3g}, '
          f'in the last 0.5 s {last.min():.4g}..{last.max():.4g} rad, velocities up to '
          f'{velocities[-500:].max():.2e} rad/s')
    assert len(errors) == int(SECONDS * 1000)
    assert errors.max() <= 0.1 + 1e-9  # never further from the target than at the release
    assert velocities[-500:].max() < 1e-3  # settled
    assert last.max() - last.min() < 1e-4
    assert last.max() > 1e-4  # the mass error leaves an offset against the PD: a real test
