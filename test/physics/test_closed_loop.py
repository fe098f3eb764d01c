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
The loop closed in process: the package's efforts drive the simulated arm (1 kHz, RK4).

- Gravity compensation, the efforts of ``inverse_dynamics(q, qd, 0)`` at each measured state,
  holds the seed arm and UR5 where they were released (drift <= 1e-9 rad over 5 s); without
  it they fall.
- A PD plus the package's feed-forward ``inverse_dynamics(r, rd, rdd)`` of a smooth reference
  tracks it at least 100 times better than the same PD alone.
"""

from inverse_dynamics import inverse_dynamics, load_model, mass_matrix
from inverse_dynamics.robot_files.urdf import model_from_urdf
import numpy as np
from physics_support import example_robot, UR5
import pytest
from support import CONFIG

pytest.importorskip('mujoco')

from inverse_dynamics.plant import SimulatedArm  # noqa: E402, I100

SECONDS = 5.0
ARMS = {
    'seed': (lambda: load_model(CONFIG / 'seed_robot.yaml'), [0.3, -0.5, 0.1, 0.4, -0.2, 0.7]),
    'ur5': (lambda: model_from_urdf(example_robot(UR5), source='ur5_robot.urdf'),
            [0.3, -1.0, 1.2, -0.5, 0.8, 0.1]),
}
AMPLITUDE = 0.3  # [rad | m] of the reference
FREQUENCY = 0.5  # [Hz]
BANDWIDTH = 20.0  # [rad/s] of the PD, whose gains scale with M(q0)


def reference(q0, t):
    """Return r, rd, rdd of q0 + A (1 - cos w t): starts at rest, smooth."""
    w = 2.0 * np.pi * FREQUENCY
    ones = np.ones_like(q0)
    return (q0 + AMPLITUDE * (1.0 - np.cos(w * t)) * ones, AMPLITUDE * w * np.sin(w * t) * ones,
            AMPLITUDE * w * w * np.cos(w * t) * ones)


def pd_gains(model, q0):
    mass = mass_matrix(model, q0)
    return BANDWIDTH ** 2 * mass, 2.0 * BANDWIDTH * mass


def tracking_error(model, q0, feed_forward: bool) -> float:
    """Return the largest |q - r| over the run of a PD, with or without the feed-forward."""
    stiffness, damping = pd_gains(model, q0)
    arm = SimulatedArm(model, initial_positions=q0)

    def controller(plant):
        r, rd, rdd = reference(q0, plant.time)
        effort = stiffness @ (r - plant.position) + damping @ (rd - plant.velocity)
        return effort + inverse_dynamics(model, r, rd, rdd) if feed_forward else effort

    positions = arm.run(controller, SECONDS)
    times = arm.timestep * np.arange(1, len(positions) + 1)
    return float(max(np.abs(q - reference(q0, t)[0]).max() for q, t in zip(positions, times)))


@pytest.mark.parametrize('arm', sorted(ARMS))
def test_gravity_compensation_holds_the_arm_and_it_falls_without(arm):
    make, q0 = ARMS[arm]
    model = make()
    zero = np.zeros(model.dof)
    held = SimulatedArm(model, initial_positions=q0).run(
        lambda plant: inverse_dynamics(model, plant.position, plant.velocity, zero), SECONDS)
    fallen = SimulatedArm(model, initial_positions=q0).run(lambda plant: None, SECONDS)
    drift, fall = np.abs(held - q0).max(), np.abs(fallen - q0).max()
    print(f'{arm}: drift {drift:.2e} rad held, {fall:.3g} rad without')
    assert drift <= 1e-9
    assert fall > 0.5


@pytest.mark.parametrize('arm', sorted(ARMS))
def test_feed_forward_tracks_100_times_better_than_the_pd_alone(arm):
    make, q0 = ARMS[arm]
    model = make()
    alone = tracking_error(model, np.array(q0), feed_forward=False)
    with_feed_forward = tracking_error(model, np.array(q0), feed_forward=True)
    print(f'{arm}: PD alone {alone:.3g}, with the feed-forward {with_feed_forward:.3g} '
          f'({alone / with_feed_forward:.0f}x)')
    assert alone >= 100.0 * with_feed_forward
    assert alone > 1e-3  # the comparison means something: the PD alone does not track
