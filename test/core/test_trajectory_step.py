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

"""The trajectory step, the tip wrench and the input watchdog without ROS (plain objects)."""

import array
import math
from types import SimpleNamespace

from inverse_dynamics import inverse_dynamics, load_model
from inverse_dynamics.mathematics.dynamics import wrench_efforts
from inverse_dynamics.node.joint_step import InputWatchdog, TipWrench, TRAJECTORY_DROP_REASONS
from inverse_dynamics.node.options import NODE_OPTIONS
from inverse_dynamics.node.trajectory_step import TrajectoryStep
import numpy as np
import pytest
from seed_case import Q, SEED_FILE

MODEL = load_model(SEED_FILE)
OPTIONS = {option.name: option.default for option in NODE_OPTIONS}
ORDER = ['joint6', 'joint2', 'joint4', 'joint1', 'joint5', 'joint3']


def trajectory(points=6, seed=0, accelerations=True):
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-1, 1, (3, points, 6))
    column = [MODEL.joint_names.index(name) for name in ORDER]
    message = SimpleNamespace(joint_names=list(ORDER), points=[
        SimpleNamespace(positions=array.array('d', q[k, column]),
                        velocities=array.array('d', qd[k, column]),
                        accelerations=array.array('d', qdd[k, column] if accelerations else []),
                        effort=array.array('d'))
        for k in range(points)])
    return message, q, qd, qdd if accelerations else 0 * qdd


def test_every_point_gets_the_core_s_efforts_in_the_message_order():
    message, q, qd, qdd = trajectory()
    step = TrajectoryStep(MODEL, OPTIONS)
    assert step.compute(message) is None
    column = [MODEL.joint_names.index(name) for name in ORDER]
    for k, point in enumerate(message.points):
        np.testing.assert_allclose(point.effort,
                                   inverse_dynamics(MODEL, q[k], qd[k], qdd[k])[column],
                                   rtol=0, atol=1e-12)
    assert not step.missing_acceleration
    message, q, qd, qdd = trajectory(accelerations=False)
    assert step.compute(message) is None and step.missing_acceleration


@pytest.mark.parametrize('switch', ['include_inertia', 'include_coriolis', 'include_gravity'])
def test_the_term_switches_apply(switch):
    message, q, qd, qdd = trajectory(seed=3)
    step = TrajectoryStep(MODEL, dict(OPTIONS, **{switch: False}))
    assert step.compute(message) is None
    point = MODEL.joint_names.index(ORDER[0])
    expected = inverse_dynamics(MODEL, q[0], 0 * qd[0] if switch == 'include_coriolis' else qd[0],
                                0 * qdd[0] if switch == 'include_inertia' else qdd[0],
                                include_gravity=switch != 'include_gravity')
    assert message.points[0].effort[0] == pytest.approx(expected[point], abs=1e-12)


def test_bad_trajectories_give_their_reason_and_touch_nothing():
    step = TrajectoryStep(MODEL, OPTIONS)
    cases = []
    message, *_ = trajectory()
    message.joint_names = ORDER[:-1]
    cases.append((message, 'missing_joint'))
    message, *_ = trajectory()
    message.joint_names = ORDER[:-1] + ['wrist']
    cases.append((message, 'unknown_joint'))
    message, *_ = trajectory()
    message.joint_names = ORDER[:-1] + ['joint6']
    cases.append((message, 'duplicate_names'))
    message, *_ = trajectory()
    message.points[2].accelerations = array.array('d', [0.0] * 5)
    cases.append((message, 'length_mismatch'))
    message, *_ = trajectory()
    message.points[4].velocities[1] = math.nan
    cases.append((message, 'non_finite'))
    for message, reason in cases:
        problem = step.compute(message)
        assert problem[0] == reason and reason in TRAJECTORY_DROP_REASONS, problem
        assert all(len(point.effort) == 0 for point in message.points)


def wrench_message(values, frame=''):
    force = SimpleNamespace(x=values[0], y=values[1], z=values[2])
    torque = SimpleNamespace(x=values[3], y=values[4], z=values[5])
    return SimpleNamespace(wrench=SimpleNamespace(force=force, torque=torque),
                           header=SimpleNamespace(frame_id=frame))


def test_the_tip_wrench_frames_and_its_expiry():
    values = [1.0, 2.0, 3.0, 0.1, 0.2, 0.3]
    wrench = TipWrench()
    assert not wrench.active(0.0, 0.5)
    assert wrench.take(MODEL, wrench_message(values, 'base'), 10.0) is None
    assert not wrench.in_tip_axes
    np.testing.assert_allclose(wrench.wrench, values)
    assert wrench.active(10.4, 0.5) and not wrench.active(10.6, 0.5)
    assert wrench.active(1e6, 0.0)  # 0: never expires
    assert wrench.take(MODEL, wrench_message(values), 11.0) is None and wrench.in_tip_axes
    assert 'neither fixed to the last link nor to the base' in wrench.take(
        MODEL, wrench_message(values, 'joint3'), 12.0)
    assert wrench.take(MODEL, wrench_message([math.inf] + values[1:]), 12.0) == \
        'wrench.force.x: must be finite, got inf'
    assert wrench.take(None, wrench_message(values), 12.0) == 'no robot model yet'
    np.testing.assert_allclose(wrench.wrench, values)  # the refusals kept the last one
    assert wrench_efforts(MODEL, Q, wrench.wrench, 'tip').shape == (6,)


def test_the_watchdog_fires_once_per_stale_episode():
    watchdog = InputWatchdog(0.0)
    assert not watchdog.check(0.5, 0.0)  # off
    assert not watchdog.check(0.2, 0.3)
    assert watchdog.check(0.4, 0.3)
    assert not watchdog.check(0.9, 0.3) and watchdog.stale
    watchdog.accepted(1.0)
    assert not watchdog.stale and not watchdog.check(1.2, 0.3)
    assert watchdog.check(1.5, 0.3) and watchdog.episodes == 2
