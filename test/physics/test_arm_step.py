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
The simulate_arm node's logic without ROS: its parameters, commands, brakes, timeouts, pushes.

An :class:`~inverse_dynamics.node.arm_step.ArmDriver` around a simulated seed arm, driven by
explicit monotonic times (no clock, no DDS); the references are the plant's own state and the
package's forward dynamics. Bad parameters and inputs: one table each, with the messages.
"""

from inverse_dynamics import inverse_dynamics, load_model
from inverse_dynamics.mathematics.model import ConfigError
from inverse_dynamics.node.arm_step import (
    ArmDriver, check_simulation_parameters, initial_positions, RESYNC_PERIODS, Schedule)
import numpy as np
import pytest
from support import CONFIG

pytest.importorskip('mujoco')

from inverse_dynamics.plant import SimulatedArm  # noqa: E402, I100

MODEL = load_model(CONFIG / 'seed_robot.yaml')
Q0 = np.array([0.3, -0.5, 0.1, 0.4, -0.2, 0.7])
HOLD = inverse_dynamics(MODEL, Q0, np.zeros(6), np.zeros(6))


def driver(**parameters):
    options = check_simulation_parameters(parameters, 'test')
    arm = SimulatedArm(MODEL, timestep=1.0 / options['rate_hz'])
    return ArmDriver(arm, options, Q0, now=0.0)


def test_held_by_the_brakes_until_the_first_command():
    arm = driver()
    for tick in range(5):
        assert arm.tick(0.001 * tick) == []
    state = arm.measurement()
    np.testing.assert_array_equal(state.position, Q0)
    assert not state.velocity.any() and not state.effort.any()
    assert arm.held and arm.arm.time == 0.0 and arm.ticks == 5
    dropped, note = arm.take_command(HOLD, 0.005)
    assert dropped is None and note == 'first effort command: the brakes are released'
    arm.tick(0.006)
    assert not arm.held and arm.arm.time == pytest.approx(0.001)
    np.testing.assert_allclose(arm.measurement().position, Q0, atol=1e-12)  # held by g(q)
    np.testing.assert_allclose(arm.measurement().effort, HOLD)


def test_a_stale_command_gives_way_to_zero_effort_and_comes_back():
    arm = driver(command_timeout=0.05)
    arm.take_command(HOLD, 0.0)
    assert arm.tick(0.04) == []
    notes = arm.tick(0.06)
    assert notes == [('warning', 'no effort command for 0.05 s (command_timeout): zero effort '
                                 'until the next one')]
    assert not arm.measurement().effort.any()
    assert arm.tick(0.07) == []  # logged once per episode
    assert arm.commands['timeouts'] == 1
    level, message, _ = arm.report(0.07)
    assert level == 1 and 'no effort command for more than 0.05 s' in message
    _, note = arm.take_command(HOLD, 0.08)
    assert note == 'effort commands again: the arm is driven by them'
    arm.tick(0.081)
    np.testing.assert_allclose(arm.measurement().effort, HOLD)


def test_no_timeout_when_it_is_zero():
    arm = driver(command_timeout=0.0)
    arm.take_command(HOLD, 0.0)
    assert arm.tick(1000.0) == []
    np.testing.assert_allclose(arm.measurement().effort, HOLD)


def test_commands_by_name_in_any_order_other_names_ignored():
    arm = driver()
    names = ['gripper'] + list(reversed(MODEL.joint_names))
    efforts = [9.0] + list(reversed(HOLD.tolist()))
    assert arm.take_named_command(names, efforts, 0.0) == (None, 'first effort command: the '
                                                                 'brakes are released')
    np.testing.assert_array_equal(arm.command, HOLD)


BAD_COMMANDS = [
    ('position', ([1.0] * 5,), 'length_mismatch', '5 efforts for the 6 joints'),
    ('position', ([1.0, float('nan')] + [0.0] * 4,), 'non_finite', 'non-finite effort'),
    ('position', ([0.0] * 5 + [2e9],), 'out_of_range', 'an effort beyond 1e+09'),
    ('name', (list(MODEL.joint_names[:5]), [0.0] * 5), 'missing_joint',
     'missing model joints: joint6'),
    ('name', (list(MODEL.joint_names) + ['joint1'], [0.0] * 7), 'duplicate_names',
     'duplicate joint names: joint1'),
    ('name', (list(MODEL.joint_names), [0.0] * 5), 'length_mismatch', '5 efforts for 6 names'),
    ('name', (list(MODEL.joint_names), [float('inf')] * 6), 'non_finite', 'non-finite effort'),
]


@pytest.mark.parametrize('kind, arguments, reason, detail', BAD_COMMANDS,
                         ids=[f'{case[0]}-{case[2]}' for case in BAD_COMMANDS])
def test_a_bad_command_is_dropped_counted_and_changes_nothing(kind, arguments, reason, detail):
    arm = driver()
    take = arm.take_command if kind == 'position' else arm.take_named_command
    dropped, note = take(*arguments, 0.0)
    assert note is None and dropped[0] == reason and detail in dropped[1]
    assert arm.command_drops[reason] == 1 and arm.held and not arm.command.any()


def test_a_push_on_a_link_until_it_is_removed_or_expires():
    arm = driver(wrench_timeout=0.5)
    arm.take_command(HOLD, 0.0)
    assert arm.take_wrench('', (0.0, 5.0, 0.0), (0.0, 0.0, 0.0), 0.0) is None
    assert arm.wrench_link == 'joint6'
    moved = arm.arm.acceleration(HOLD)
    assert np.abs(moved).max() > 1.0
    arm.tick(0.4)
    assert arm.wrenches == {'accepted': 1, 'expired': 0}
    arm.tick(0.6)
    assert arm.wrenches['expired'] == 1
    arm.arm.set_state(Q0)
    np.testing.assert_allclose(arm.arm.acceleration(HOLD), 0.0, atol=1e-9)
    assert arm.take_wrench('joint3', (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.7) is None
    assert arm.take_wrench('joint3', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.8) is None  # removes
    assert arm.wrench_received is None
    arm.arm.set_state(Q0)
    np.testing.assert_allclose(arm.arm.acceleration(HOLD), 0.0, atol=1e-9)


@pytest.mark.parametrize('link, force, message', [
    ('base', (1.0, 0.0, 0.0), "frame 'base' is not a moving link of the model (one of joint1"),
    ('tool', (1.0, 0.0, 0.0), "frame 'tool' is not a moving link"),
    ('joint2', (float('nan'), 0.0, 0.0), 'non-finite wrench'),
])
def test_a_bad_wrench_is_refused(link, force, message):
    arm = driver()
    assert message in arm.take_wrench(link, force, (0.0, 0.0, 0.0), 0.0)
    assert sum(arm.wrench_drops.values()) == 1 and arm.wrenches['accepted'] == 0


def test_a_diverging_arm_is_put_back_and_held():
    arm = driver()
    arm.take_command([0.0] * 5 + [1e9], 0.0)  # accepted, but the wrist cannot take it
    notes = arm.tick(0.001)
    assert arm.held and arm.divergences == 1
    assert notes[-1][0] == 'error' and 'the simulation diverged' in notes[-1][1]
    np.testing.assert_array_equal(arm.measurement().position, Q0)
    assert np.isfinite(arm.measurement().velocity).all()


def test_deadlines_and_the_report():
    arm = driver()
    arm.take_command(HOLD, 0.0)
    for tick in range(10):
        arm.tick(0.001 * tick)
        late = 0.0015 if tick in (3, 7) else 0.0005
        arm.deadline(0.001 * tick, 0.001 * tick + late, 0.001 * (tick + 1))
    level, message, values = arm.report(0.01)
    values = dict(values)
    assert level == 1 and message == '2 of 10 steps missed their deadline in the last period'
    assert values['deadline_misses'] == '2' and values['deadline_miss_ratio'] == '0.200000'
    assert float(values['late_max_us']) == pytest.approx(500.0, rel=1e-6)
    assert values['steps'] == '10' and values['held'] == 'False'
    assert values['rate_hz'] == '1000.0' and values['friction'] == 'model'
    level, message, values = arm.report(0.02)  # a new period: no misses in it
    assert level == 0 and dict(values)['deadline_misses_in_period'] == '0'


def test_the_schedule_waits_for_each_period_and_gives_up_far_behind():
    schedule = Schedule(0.001, now=10.0)
    assert schedule.wait(10.0) == 0.0 and schedule.due == pytest.approx(10.001)
    assert schedule.advance(10.0004) is False
    assert schedule.wait(10.0005) == pytest.approx(0.0005)
    assert schedule.advance(10.0021) is False  # late: the next tick starts at once
    assert schedule.wait(10.0021) == 0.0
    behind = schedule.due + RESYNC_PERIODS * 0.001 + 0.0101
    assert schedule.advance(behind) is True
    assert schedule.due == pytest.approx(behind + 0.001)


BAD_PARAMETERS = [
    ({'rate_hz': 0.5}, 'test: rate_hz: must be >= 1.0, got 0.5'),
    ({'rate_hz': 'fast'}, 'test: rate_hz: must be a number'),
    ({'integrator': 'rk4'}, 'test: integrator: must be one of RK4, Euler, implicitfast'),
    ({'friction': 'tanh'}, 'test: friction: must be one of model, mujoco, none'),
    ({'command_timeout': -1.0}, 'test: command_timeout: must be >= 0.0'),
    ({'position_noise': -0.1}, 'test: position_noise: must be >= 0.0'),
    ({'noise_seed': 1.5}, 'test: noise_seed: must be an integer'),
    ({'noise_seed': -2}, 'test: noise_seed: must be >= -1'),
    ({'realtime_priority': 100}, 'test: realtime_priority: must be <= 99'),
    ({'realtime_priority': -1}, 'test: realtime_priority: must be >= 0'),
    ({'initial_positions': 'up'}, 'test: initial_positions: must be a list of numbers'),
    ({'initial_positions': [0.1, float('nan')]}, 'test: initial_positions: must be finite'),
    ({'diagnostics_period': 0.001}, 'test: diagnostics_period: must be 0 (off) or >= 0.01'),
    ({'model_source': 'file'}, 'test: model_source: must be one of parameters'),
]


@pytest.mark.parametrize('values, message', BAD_PARAMETERS,
                         ids=[next(iter(values)) + str(index)
                              for index, (values, _) in enumerate(BAD_PARAMETERS)])
def test_bad_parameters_name_themselves(values, message):
    with pytest.raises(ConfigError) as raised:
        check_simulation_parameters(values, 'test')
    assert str(raised.value).startswith(message)


def test_parameters_defaults_integers_and_initial_positions():
    options = check_simulation_parameters({'rate_hz': 500, 'joints': ['a']}, 'test')
    assert options['rate_hz'] == 500.0 and isinstance(options['rate_hz'], float)
    assert options['command_timeout'] == 0.1 and options['noise_seed'] == -1
    np.testing.assert_array_equal(initial_positions([0.0], 6, MODEL.joint_names, 'f'),
                                  np.zeros(6))
    np.testing.assert_array_equal(initial_positions([], 6, MODEL.joint_names, 'f'), np.zeros(6))
    np.testing.assert_array_equal(initial_positions(Q0.tolist(), 6, MODEL.joint_names, 'f'), Q0)
    with pytest.raises(ConfigError, match=r'f: initial_positions: must list 6 positions, one '
                                          r'per joint \(joint1, .*\), got 2'):
        initial_positions([0.1, 0.2], 6, MODEL.joint_names, 'f')
