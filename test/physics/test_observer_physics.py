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
The external-torque observer on the simulated arm (MuJoCo, RK4 at 1 kHz, in process).

UR5 (its URDF, pushed at ``tool0``, 82 mm beyond its last joint) and the seed arm with drives
(armature, viscous and Coulomb friction added to config/seed_robot.yaml, pushed at its last
joint's frame) are held by a PD with gravity compensation and pushed with 10 N + 0.1 N m in the
link's axes. The observer reads what a torque-sensing driver reports (the applied efforts) and
uses the model the plant simulates (for the seed arm, its inertias as padded for MuJoCo, which
leave M, C and g unchanged); its reference is J^T F with the package's frame Jacobian at the
arm's pose.

- Without noise, once the arm has settled under the push, r is J^T F to 1e-6 relative, and
  the wrench at the pushed frame is the push (UR5: six independent joints).
- With 1e-3 rad/s of velocity noise and 0.05 N m of effort noise, the mean of r over 1 s is
  within 2 % of J^T F; the largest |r| of a joint over 0.8 s without contact is its floor,
  and a threshold of 3 x the floor detects the push within 20 ms.
- At those thresholds, 60 s of exciting motion without contact (a PD and the feed-forward
  along sums of sinusoids) raise no collision.
"""

from inverse_dynamics import (
    CollisionDetector, external_wrench, frame_jacobian, inverse_dynamics, load_model,
    mass_matrix, model_from_parameters, model_to_parameters, MomentumObserver)
from inverse_dynamics.mathematics.model import flatten_parameters
from inverse_dynamics.robot_files.urdf import model_from_urdf
import numpy as np
from physics_support import example_robot, UR5
import pytest
from support import CONFIG

pytest.importorskip('mujoco')

from inverse_dynamics.plant import SimulatedArm  # noqa: E402, I100

GAIN = 50.0  # [1/s]
FORCE = np.array([10.0, 0.0, 0.0])  # [N], in the pushed link's axes
TORQUE = np.array([0.0, 0.0, 0.1])  # [N m]
NOISE = (0.0, 1e-3, 0.05)  # position [rad], velocity [rad/s], effort [N m] standard deviations
BANDWIDTH = 20.0  # [rad/s] of the holding PD, whose gains scale with M(q0)


def seed_with_drives():
    tree = model_to_parameters(load_model(CONFIG / 'seed_robot.yaml'))
    for name in tree['joints']:
        tree[name].update(armature=0.01, friction={'viscous': 0.1, 'coulomb': 0.2,
                                                   'smoothing_velocity': 0.5})
    return model_from_parameters(flatten_parameters(tree), 'seed_robot.yaml with drives')


ARMS = {
    'ur5': (lambda: model_from_urdf(example_robot(UR5), source='ur5_robot.urdf'),
            [0.3, -1.0, 1.2, -0.5, 0.8, 0.1], 'tool0'),
    'seed': (seed_with_drives, [0.3, -0.5, 0.1, 0.4, -0.2, 0.7], 'joint6'),
}


class PushedArm:
    """An arm held at q0 by a PD with gravity compensation, and its observer."""

    def __init__(self, arm_name, noise=None, seed=0):
        make, q0, self.link = ARMS[arm_name]
        self.q0 = np.array(q0)
        self.arm = SimulatedArm(make(), initial_positions=self.q0, noise=noise, seed=seed)
        self.model = self.arm.simulation.model  # what MuJoCo simulates (padded inertias)
        mass = mass_matrix(self.model, self.q0)
        self.stiffness, self.damping = BANDWIDTH ** 2 * mass, 2.0 * BANDWIDTH * mass
        self.observer = MomentumObserver(self.model, GAIN)
        self.zero = np.zeros(self.model.dof)

    def push(self):
        self.arm.set_wrench(self.link, FORCE, TORQUE, axes='link')

    def expected(self):
        """Return J^T F of the push at the arm's pose now."""
        jacobian = frame_jacobian(self.model, self.arm.position, self.link, 'frame')
        return jacobian.T @ np.concatenate([FORCE, TORQUE])

    def step(self, reference=None):
        """Advance 1 ms (holding q0, or tracking (r, rd, rdd)); return (t, r)."""
        arm = self.arm
        q, qd = arm.position, arm.velocity
        if reference is None:
            target, rate, feed_forward = self.q0, self.zero, inverse_dynamics(
                self.model, q, self.zero, self.zero)
        else:
            target, rate, acceleration = reference
            feed_forward = inverse_dynamics(self.model, target, rate, acceleration)
        arm.step(feed_forward + self.stiffness @ (target - q) + self.damping @ (rate - qd))
        measured = arm.measure()
        return measured.time, self.observer.update(measured.time, measured.position,
                                                   measured.velocity, measured.effort)


@pytest.mark.parametrize('arm_name', sorted(ARMS))
def test_without_noise_the_settled_estimate_is_j_transpose_f(arm_name):
    pushed = PushedArm(arm_name)
    for _ in range(200):
        pushed.step()
    pushed.push()
    for _ in range(3000):
        _, r = pushed.step()
    expected = pushed.expected()
    error = np.abs(r - expected).max() / np.abs(expected).max()
    print(f'{arm_name}: J^T F {np.round(expected, 4).tolist()}, relative error {error:.1e}')
    assert error <= 1e-6
    if arm_name == 'ur5':
        wrench = external_wrench(pushed.model, pushed.arm.position, r, pushed.link, 'frame')
        applied = np.concatenate([FORCE, TORQUE])
        print(f'{arm_name}: wrench at {pushed.link} {wrench.tolist()}')
        np.testing.assert_allclose(wrench, applied, rtol=0, atol=1e-6 * np.abs(applied).max())


def measure_floor(pushed, seconds=1.0):
    """Return each joint's largest |r| without contact after the first 0.2 s of ``seconds``."""
    floor = np.zeros(pushed.model.dof)
    for k in range(int(round(seconds * 1000))):
        _, r = pushed.step()
        if k >= 200:
            floor = np.maximum(floor, np.abs(r))
    return floor


@pytest.mark.parametrize('arm_name', sorted(ARMS))
def test_with_noise_the_mean_is_within_2_percent_and_3_floors_detect_within_20_ms(arm_name):
    pushed = PushedArm(arm_name, noise=NOISE, seed=11)
    floor = measure_floor(pushed)
    detector = CollisionDetector(pushed.model.joint_names, 3.0 * floor, hold=0.0)
    onset = pushed.arm.time
    pushed.push()
    detected = None
    estimates, expected = [], []
    for k in range(2000):
        t, r = pushed.step()
        if detector.update(int(round(t * 1e9)), r) == 'started' and detected is None:
            detected = t - onset
        if k >= 1000:
            estimates.append(r)
            expected.append(pushed.expected())
    mean, reference = np.mean(estimates, axis=0), np.mean(expected, axis=0)
    scale = np.abs(reference).max()
    print(f'{arm_name}: floor {np.round(floor, 4).tolist()} N m | N at K = {GAIN:g} 1/s; '
          f'detected after {detected * 1e3:.0f} ms; mean error '
          f'{np.abs(mean - reference).max() / scale:.2%} of |J^T F|')
    assert detected is not None and detected <= 0.020
    np.testing.assert_allclose(mean, reference, rtol=0, atol=0.02 * scale)


@pytest.mark.parametrize('arm_name', sorted(ARMS))
def test_sixty_seconds_of_exciting_motion_raise_no_collision_at_3_floors(arm_name):
    pushed = PushedArm(arm_name, noise=NOISE, seed=23)
    floor = measure_floor(pushed)
    detector = CollisionDetector(pushed.model.joint_names, 3.0 * floor, hold=0.0)
    rng = np.random.default_rng(5)
    dof = pushed.model.dof
    amplitude = rng.uniform(0.2, 0.5, (3, dof)) / 3.0  # [rad | m], three sinusoids per joint
    omega = 2.0 * np.pi * rng.uniform(0.1, 0.6, (3, dof))
    start = pushed.arm.time
    # Ramped in over 2 s, so that the motion starts from rest.
    worst = np.zeros(dof)
    for _ in range(60_000):
        t = pushed.arm.time + 0.001 - start
        ramp = min(1.0, t / 2.0)
        angle = omega * t
        target = pushed.q0 + ramp * (amplitude * np.sin(angle)).sum(axis=0)
        rate = ramp * (amplitude * omega * np.cos(angle)).sum(axis=0)
        acceleration = -ramp * (amplitude * omega ** 2 * np.sin(angle)).sum(axis=0)
        stamp, r = pushed.step((target, rate, acceleration))
        worst = np.maximum(worst, np.abs(r))
        assert detector.update(int(round(stamp * 1e9)), r) is None, (
            f'false collision at t = {t:.3f} s: {detector.current}')
    assert np.abs(pushed.arm.velocity).max() > 0.0
    print(f'{arm_name}: largest |r| over 60 s of motion / threshold: '
          f'{np.round(worst / (3.0 * floor), 3).tolist()}')
    assert detector.collisions == 0
