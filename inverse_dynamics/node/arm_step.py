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
The simulate_arm node without ROS: its parameters, and one real-time tick of the arm.

:data:`SIMULATION_PARAMETERS` are the node's own parameters, all fixed at start-up (the
robot's come from the same parameters as the inverse_dynamics node's);
:func:`check_simulation_parameters` validates them. :class:`ArmDriver` holds a
:class:`~inverse_dynamics.plant.arm.SimulatedArm` and what the node receives: the latest
effort command (by position or by name), the external wrench, and when each arrived. Each
:meth:`~ArmDriver.tick` steps the arm once with the command in force: none while the arm is
held (as by brakes, until the first command), zero once the command is older than
``command_timeout``. The driver counts accepted and dropped inputs and deadline misses of the
real-time loop (:class:`Schedule`), and computes the diagnostics. Units: s, rad, m, N m, N.
"""

from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Tuple

from inverse_dynamics.mathematics.model import check_number, ConfigError, MAGNITUDE_LIMIT
from inverse_dynamics.node.joint_step import ERROR, joint_index, OK, WARN
from inverse_dynamics.node.options import NODE_OPTIONS, NodeOption, Topic
from inverse_dynamics.plant.arm import SimulatedArm, UnstableSimulation
from inverse_dynamics.plant.mjcf import FRICTION_MODES, INTEGRATORS
import numpy as np

NODE_NAME = 'simulate_arm'
_SHARED = {option.name: option for option in NODE_OPTIONS
           if option.name in ('model_source', 'base_link', 'tip_link')}


@dataclass(frozen=True)
class ListParameter:
    """A parameter of a type NodeOption does not check: a list of floats, or an integer."""

    name: str
    default: Any
    description: str
    minimum: Optional[int] = None  # of an integer
    maximum: Optional[int] = None

    def check(self, value):
        """Return ``value`` checked, or raise ``ValueError`` naming the parameter."""
        if isinstance(self.default, int):
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f'{self.name}: must be an integer, got {value!r}')
            if self.minimum is not None and value < self.minimum:
                raise ValueError(f'{self.name}: must be >= {self.minimum}, got {value!r}')
            if self.maximum is not None and value > self.maximum:
                raise ValueError(f'{self.name}: must be <= {self.maximum}, got {value!r}')
            return value
        if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
            raise ValueError(f'{self.name}: must be a list of numbers, got {value!r}')
        return [check_number(item, self.name, limit=None) for item in value]


SIMULATION_PARAMETERS = (
    _SHARED['model_source'], _SHARED['base_link'], _SHARED['tip_link'],
    NodeOption('rate_hz', 1000.0,
               'Simulation steps per second of real time [Hz]; each step simulates 1 / rate_hz '
               'seconds and publishes one joint_states message.',
               minimum=1.0, maximum=20000.0),
    NodeOption('integrator', 'RK4', "MuJoCo's integrator.", choices=INTEGRATORS),
    NodeOption('friction', 'model',
               'The drives\' friction: "model" (the robot file\'s law viscous qd + coulomb '
               'tanh(qd / s), applied as a force), "mujoco" (MuJoCo\'s damping and '
               'frictionloss: a dry-friction constraint) or "none".',
               choices=FRICTION_MODES),
    ListParameter('initial_positions', [0.0],
                  'Joint positions [rad | m] in model order where the arm is held, as by '
                  'brakes, until the first effort command arrives ([] or [0.0]: all zero).'),
    NodeOption('command_timeout', 0.1,
               'An effort command older than this [s] gives way to zero effort, logged (0: a '
               'command holds until replaced).', minimum=0.0),
    NodeOption('position_noise', 0.0,
               'Standard deviation [rad | m] of the Gaussian noise on joint_states.position.',
               minimum=0.0),
    NodeOption('velocity_noise', 0.0,
               'Standard deviation [rad/s | m/s] of the noise on joint_states.velocity.',
               minimum=0.0),
    NodeOption('effort_noise', 0.0,
               'Standard deviation [N m | N] of the noise on joint_states.effort.',
               minimum=0.0),
    ListParameter('noise_seed', -1, 'Seed of the noise generator (-1: fresh entropy).',
                  minimum=-1),
    ListParameter('realtime_priority', 0,
                  'SCHED_FIFO priority (1 to 99) of the stepping thread, as ros2_control runs '
                  'its loop, so that a busy machine delays it less; it needs the permission '
                  '(CAP_SYS_NICE or an rtprio limit) and falls back to normal scheduling with a '
                  'warning without it (0: normal scheduling).', minimum=0, maximum=99),
    NodeOption('wrench_timeout', 0.0,
               'An external_wrench not renewed within this time [s] stops acting (0: it acts '
               'until replaced; a zero wrench removes it).', minimum=0.0),
    NodeOption('diagnostics_period', 1.0,
               'Period [s] of the DiagnosticArray on /diagnostics, 0.01 to 3600; 0 disables it.',
               minimum=0.0, maximum=3600.0, smallest_nonzero=0.01),
)
SIMULATION_TOPICS = (
    Topic('effort_commands', 'std_msgs/Float64MultiArray', True,
          'joint efforts in model order (what a forward_command_controller takes)'),
    Topic('joint_efforts', 'sensor_msgs/JointState', True,
          'joint efforts by name (every model joint; other names ignored)'),
    Topic('external_wrench', 'geometry_msgs/WrenchStamped', True,
          'a push on the link header.frame_id (empty: the last), at its origin, in its axes'),
    Topic('robot_description', 'std_msgs/String', True,
          'the URDF, with model_source robot_description only'),
    Topic('joint_states', 'sensor_msgs/JointState', False,
          'position, velocity and applied effort after every step, model order'),
    Topic('/diagnostics', 'diagnostic_msgs/DiagnosticArray', False,
          'deadline misses, command timeouts, dropped inputs (diagnostics_period)'),
)
SIMULATION_PARAMETER_NAMES = frozenset(parameter.name for parameter in SIMULATION_PARAMETERS)
# Why an input is dropped, in the order the diagnostics list them.
COMMAND_DROP_REASONS = ('length_mismatch', 'non_finite', 'out_of_range', 'missing_joint',
                        'duplicate_names')
WRENCH_DROP_REASONS = ('non_finite', 'unknown_link')
# A loop that falls this many periods behind gives up catching up and starts again from now.
RESYNC_PERIODS = 20


def check_simulation_parameters(values: Mapping[str, Any], source: str) -> Dict[str, Any]:
    """
    Return the node's own parameters checked and typed (defaults for the missing ones).

    :param values: flat parameter values (the robot's may be among them: ignored here).
    :param source: what to name in messages.
    :return: name -> value.
    :raises ConfigError: naming the source and the parameter.
    """
    checked = {}
    for parameter in SIMULATION_PARAMETERS:
        value = values.get(parameter.name, parameter.default)
        if isinstance(parameter.default, float) and isinstance(value, int) \
                and not isinstance(value, bool):
            value = float(value)  # -p rate_hz:=500 arrives as an integer
        try:
            checked[parameter.name] = parameter.check(value)
        except ValueError as error:
            raise ConfigError(f'{source}: {error}') from error
    return checked


def initial_positions(values, dof: int, joint_names, source: str) -> np.ndarray:
    """
    Return the initial joint positions of ``initial_positions`` (empty or [0.0]: zeros).

    :raises ConfigError: if the list has neither 0, 1 (zero) nor ``dof`` entries.
    """
    values = list(values)
    if not values or values == [0.0]:
        return np.zeros(dof)
    if len(values) != dof:
        raise ConfigError(f'{source}: initial_positions: must list {dof} positions, one per '
                          f'joint ({", ".join(joint_names)}), got {len(values)}: {values}')
    return np.array(values, dtype=float)


class ArmDriver:
    """
    One simulated arm and its inputs, stepped one tick at a time (see the module docstring).

    The node calls :meth:`take_command`, :meth:`take_named_command` and :meth:`take_wrench`
    from its callbacks, and :meth:`tick` then :meth:`deadline` from its real-time loop.
    """

    def __init__(self, arm: SimulatedArm, options: Mapping[str, Any], initial: np.ndarray,
                 now: float):
        """
        Hold ``arm`` at ``initial`` until the first command.

        :param arm: the simulated arm.
        :param options: checked :data:`SIMULATION_PARAMETERS` values.
        :param initial: the initial joint positions [rad | m].
        :param now: the monotonic time [s].
        """
        self.arm = arm
        self.options = dict(options)
        self.initial = np.array(initial, dtype=float)
        self.joint_names = arm.joint_names
        self.period = 1.0 / options['rate_hz']
        self.command = np.zeros(arm.dof)
        self.command_received = None  # monotonic [s] of the last accepted command
        self.held = True
        self.timed_out = False
        self.ticks = 0
        self.commands = {'accepted': 0, 'timeouts': 0}
        self.command_drops = dict.fromkeys(COMMAND_DROP_REASONS, 0)
        self.wrenches = {'accepted': 0, 'expired': 0}
        self.wrench_drops = dict.fromkeys(WRENCH_DROP_REASONS, 0)
        self.wrench_received = None
        self.wrench_link = ''
        self.divergences = 0
        self.misses = 0
        self.resyncs = 0
        self.late_max = 0.0  # [s] the latest a step finished past its deadline
        self._index_cache: Dict[tuple, Any] = {}
        self._new_period(now)
        arm.set_state(self.initial)

    def _new_period(self, now: float):
        self.period_values = {'start': now, 'ticks': 0, 'misses': 0, 'step_ns': 0,
                              'step_max_ns': 0, 'wake_max_ns': 0, 'commands': 0, 'dropped': 0}

    # Inputs ----------------------------------------------------------------------------------

    def _accept(self, efforts: np.ndarray, now: float) -> Optional[str]:
        self.command = efforts
        was_timed_out, was_held = self.timed_out, self.held
        self.command_received = now
        self.timed_out = self.held = False
        self.commands['accepted'] += 1
        self.period_values['commands'] += 1
        if was_held:
            return 'first effort command: the brakes are released'
        if was_timed_out:
            return 'effort commands again: the arm is driven by them'
        return None

    def _drop(self, reason: str, detail: str) -> Tuple[str, str]:
        self.command_drops[reason] += 1
        self.period_values['dropped'] += 1
        return reason, detail

    def take_command(self, efforts, now: float):
        """
        Take an effort command in model order (``Float64MultiArray.data``).

        :param efforts: one effort per joint [N m | N].
        :param now: the monotonic time of reception [s].
        :return: ``(None, note)`` if accepted (note: a line to log, or None), else
            ``((reason, detail), None)`` with a reason of :data:`COMMAND_DROP_REASONS`.
        """
        values = np.array(efforts, dtype=float)
        if values.shape != (self.arm.dof,):
            return self._drop('length_mismatch', f'{len(values)} efforts for the '
                                                 f'{self.arm.dof} joints'), None
        if not np.isfinite(values).all():
            return self._drop('non_finite', f'non-finite effort: {values.tolist()}'), None
        if np.abs(values).max() > MAGNITUDE_LIMIT:
            return self._drop('out_of_range', f'an effort beyond {MAGNITUDE_LIMIT:.0e}: '
                                              f'{values.tolist()}'), None
        return None, self._accept(values, now)

    def take_named_command(self, names, efforts, now: float):
        """
        Take an effort command by joint name (``JointState.name`` and ``.effort``).

        Every model joint must be named; other names are ignored.

        :return: as :meth:`take_command`.
        """
        names = tuple(names)
        if len(efforts) != len(names):
            return self._drop('length_mismatch',
                              f'{len(efforts)} efforts for {len(names)} names'), None
        index = self._index_cache.get(names)
        if index is None:
            if len(self._index_cache) > 64:
                self._index_cache.clear()
            index = self._index_cache[names] = joint_index(names, self.joint_names, True)
        if isinstance(index, tuple):
            return self._drop(*index), None
        return self.take_command(np.asarray(efforts, dtype=float)[index], now)

    def take_wrench(self, link: str, force, torque, now: float) -> Optional[str]:
        """
        Take an external wrench: on ``link`` (empty: the last joint's), at its origin, in its axes.

        :param link: a frame of the model fixed to a moving link.
        :param force: [N] that the environment exerts on the link.
        :param torque: [N m].
        :param now: the monotonic time of reception [s].
        :return: None if accepted, else why it was refused.
        """
        model = self.arm.model
        name = link or model.joint_names[-1]
        values = np.concatenate([np.asarray(force, float), np.asarray(torque, float)])
        if not np.isfinite(values).all():
            self.wrench_drops['non_finite'] += 1
            return f'non-finite wrench {values.tolist()}'
        found = model.frames.get(name)
        if found is None or found.joint < 0:
            self.wrench_drops['unknown_link'] += 1
            moving = [key for key, frame in model.frames.items() if frame.joint >= 0]
            return f'frame {name!r} is not a moving link of the model (one of ' \
                   f'{", ".join(moving)})'
        if not values.any():
            self.arm.clear_wrench()
            self.wrench_received = None
        else:
            self.arm.set_wrench(name, values[:3], values[3:], axes='link')
            self.wrench_received = now
        self.wrench_link = name
        self.wrenches['accepted'] += 1
        return None

    # The loop --------------------------------------------------------------------------------

    def tick(self, now: float) -> List[Tuple[str, str]]:
        """
        Advance the arm by one step with the command in force.

        :param now: the monotonic time [s].
        :return: lines to log, as (``info`` | ``warning`` | ``error``, text).
        """
        notes = []
        self.ticks += 1
        self.period_values['ticks'] += 1
        timeout = self.options['command_timeout']
        if (not self.held and not self.timed_out and timeout > 0.0
                and now - self.command_received > timeout):
            self.timed_out = True
            self.commands['timeouts'] += 1
            notes.append(('warning', f'no effort command for {timeout:g} s (command_timeout): '
                                     'zero effort until the next one'))
        wrench_timeout = self.options['wrench_timeout']
        if (self.wrench_received is not None and wrench_timeout > 0.0
                and now - self.wrench_received > wrench_timeout):
            self.arm.clear_wrench()
            self.wrench_received = None
            self.wrenches['expired'] += 1
        if self.held:
            return notes
        try:
            self.arm.step(None if self.timed_out else self.command)
        except UnstableSimulation as error:
            self.divergences += 1
            self.held = True
            self.arm.set_state(self.initial)
            notes.append(('error', f'{error}; the arm is put back at initial_positions and '
                                   'held until the next effort command'))
        return notes

    def deadline(self, started: float, finished: float, due: float):
        """
        Count one tick's timing: it started at ``started`` and should have ended by ``due``.

        :param started: monotonic time [s] the tick began.
        :param finished: monotonic time [s] its joint state was published.
        :param due: the tick's deadline [s]: the start of the next period.
        """
        elapsed_ns = int((finished - started) * 1e9)
        values = self.period_values
        values['step_ns'] += elapsed_ns
        values['step_max_ns'] = max(values['step_max_ns'], elapsed_ns)
        # How late the thread woke for its period (the machine's share of a miss).
        woke_ns = int((started - (due - self.period)) * 1e9)
        values['wake_max_ns'] = max(values['wake_max_ns'], woke_ns)
        if finished > due:
            self.misses += 1
            values['misses'] += 1
            self.late_max = max(self.late_max, finished - due)

    def measurement(self):
        """Return the joint state to publish (held: the brakes' position, at rest)."""
        return self.arm.measure()

    def report(self, now: float):
        """
        Return the diagnostics of the period that ends now, and start a new period.

        :return: ``(level, message, values)`` as the inverse_dynamics node's diagnostics.
        """
        values = self.period_values
        self._new_period(now)
        elapsed = max(now - values['start'], 1e-9)
        ticks = values['ticks']
        ratio = self.misses / self.ticks if self.ticks else 0.0
        if self.timed_out:
            level, message = WARN, (f'no effort command for more than '
                                    f'{self.options["command_timeout"]:g} s: zero effort')
        elif values['misses']:
            level, message = WARN, (f'{values["misses"]} of {ticks} steps missed their '
                                    'deadline in the last period')
        elif self.divergences and self.held:
            level, message = ERROR, 'the simulation diverged: the arm is held'
        elif self.held:
            level, message = OK, 'held at initial_positions until the first effort command'
        else:
            level, message = OK, 'ok'
        pairs = [
            ('simulated_time_s', f'{self.arm.time:.6f}'),
            ('steps', str(self.ticks)),
            ('rate_hz', f'{ticks / elapsed:.1f}'),
            ('deadline_misses', str(self.misses)),
            ('deadline_miss_ratio', f'{ratio:.6f}'),
            ('deadline_misses_in_period', str(values['misses'])),
            ('late_max_us', f'{self.late_max * 1e6:.1f}'),
            ('resyncs', str(self.resyncs)),
            ('step_time_mean_us', f'{values["step_ns"] / ticks / 1e3 if ticks else 0.0:.1f}'),
            ('step_time_max_us', f'{values["step_max_ns"] / 1e3:.1f}'),
            ('wake_late_max_us', f'{values["wake_max_ns"] / 1e3:.1f}'),
            ('held', str(self.held)),
            ('commands.accepted', str(self.commands['accepted'])),
            ('commands.timeouts', str(self.commands['timeouts'])),
            ('divergences', str(self.divergences)),
        ]
        pairs += [(f'commands.dropped.{reason}', str(count))
                  for reason, count in self.command_drops.items()]
        pairs += [('external_wrench', 'none' if self.wrench_received is None
                   else f'on {self.wrench_link}')]
        pairs += [(f'external_wrench.{key}', str(count)) for key, count in self.wrenches.items()]
        pairs += [(f'external_wrench.dropped.{reason}', str(count))
                  for reason, count in self.wrench_drops.items()]
        pairs += [(name, str(value)) for name, value in self.options.items()]
        return level, message, pairs


class Schedule:
    """The real-time loop's periods: when the next tick starts, and when it is due."""

    def __init__(self, period: float, now: float):
        """Start the first period at ``now`` (monotonic [s]); each lasts ``period`` [s]."""
        self.period = period
        self.due = now + period  # the end of the current period: its tick's deadline

    def wait(self, now: float) -> float:
        """Return how long [s] to sleep from ``now`` until the current period starts."""
        return max(0.0, self.due - self.period - now)

    def advance(self, finished: float) -> bool:
        """
        Move to the next period after a tick that finished at ``finished``.

        A loop that fell more than :data:`RESYNC_PERIODS` behind starts again from
        ``finished`` instead of running the missed ticks back to back.

        :return: whether it started again (a resynchronization).
        """
        self.due += self.period
        if finished > self.due + RESYNC_PERIODS * self.period:
            self.due = finished + self.period
            return True
        return False
