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
Simulation benchmark: the plant's step, and simulate_arm in real time with the node in the loop.

- ``sim_step_us``: one :meth:`~inverse_dynamics.plant.arm.SimulatedArm.step` of the 6-joint
  seed arm with MuJoCo's RK4 (the whole Python step: the effort's checks, saturation, MuJoCo's
  ``mj_step``), median of interleaved rounds, beside ``mj_step`` alone (``sim_mj_step_us``).
- ``sim_deadline_miss_ratio``: ``simulate_arm`` at 1 kHz closing the loop with the
  inverse_dynamics node (its gravity compensation holds the arm), both as processes; the
  share of steps published after their deadline (the start of the next period) over the
  measured window, read from simulate_arm's ``/diagnostics`` at its start and end. The
  stepping thread runs with ``realtime_priority`` 50 (SCHED_FIFO, as ros2_control runs its
  loop); ``sim_deadline_miss_ratio_normal`` is the same loop, shorter, with normal scheduling
  (the parameter's default), which a busy machine delays more.

DDS discovery stays on this machine: the processes get ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``
and this benchmark's own ROS_DOMAIN_ID (41).

Run: ``python benchmarks/bench_sim.py [--duration 30] [--rounds 15]``.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

BENCHMARK_DIRECTORY = os.path.dirname(os.path.abspath(__file__))
REPOSITORY = os.path.dirname(BENCHMARK_DIRECTORY)
PARAMS_FILE = os.path.join(REPOSITORY, 'config', 'seed_robot.yaml')
DOMAIN_ID = 41
Q0 = [0.3, -0.5, 0.1, 0.4, -0.2, 0.7]
READY_TIMEOUT = 90.0  # [s] numba's cache, MuJoCo and DDS discovery on a busy machine
WARMUP = 2.0  # [s] of the closed loop before the measured window
PROGRAMS = {'simulate_arm': 'inverse_dynamics.node.simulate_arm_node',
            'inverse_dynamics_node': 'inverse_dynamics.node.inverse_dynamics_node'}


def step_times(rounds: int, steps: int = 2000):
    """
    Return the median time [us] of SimulatedArm.step and of mj_step alone, interleaved.

    :param rounds: alternations of the two.
    :param steps: steps per round and kind.
    :return: {'sim_step_us', 'sim_mj_step_us'}.
    """
    import mujoco

    from inverse_dynamics import inverse_dynamics, load_model, SimulatedArm

    model = load_model(PARAMS_FILE)
    arm = SimulatedArm(model, initial_positions=Q0)
    effort = inverse_dynamics(model, np.array(Q0), np.zeros(6), np.zeros(6))
    plant, bare = [], []
    for _ in range(rounds):
        arm.set_state(Q0)
        started = time.perf_counter()
        for _ in range(steps):
            arm.step(effort)
        plant.append((time.perf_counter() - started) / steps * 1e6)
        arm.set_state(Q0)
        started = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(arm.mj_model, arm.mj_data)
        bare.append((time.perf_counter() - started) / steps * 1e6)
    return {'sim_step_us': round(float(np.median(plant)), 2),
            'sim_mj_step_us': round(float(np.median(bare)), 2)}


def _environment():
    environment = dict(os.environ)
    environment['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    environment['ROS_DOMAIN_ID'] = str(DOMAIN_ID)
    environment['PYTHONUNBUFFERED'] = '1'
    return environment


def _start(program, namespace, arguments, log):
    return subprocess.Popen(
        [sys.executable, '-m', PROGRAMS[program], '--ros-args', '-r', f'__ns:={namespace}',
         '--params-file', PARAMS_FILE, *arguments],
        stdout=log, stderr=subprocess.STDOUT, env=_environment())


def _stop(process):
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(10)


def closed_loop(duration: float, priority: int = 50, log=print):
    """
    Run simulate_arm and the node in a loop; return the measured window's deadline figures.

    Runs in a child process of its own (``--role loop``) so that rclpy starts on this
    benchmark's domain; returns what it prints as JSON.

    :param duration: the measured window [s].
    :param priority: simulate_arm's realtime_priority.
    :param log: a function for progress lines.
    :return: {'sim_deadline_miss_ratio', 'sim_steps', 'sim_deadline_misses', ...}.
    """
    result = subprocess.run([sys.executable, os.path.abspath(__file__), '--role', 'loop',
                             '--duration', str(duration), '--priority', str(priority)],
                            capture_output=True, text=True,
                            env=_environment(), timeout=duration + 4 * READY_TIMEOUT)
    if result.returncode != 0:
        raise RuntimeError(f'the closed loop failed: {result.stdout[-2000:]}'
                           f'{result.stderr[-2000:]}')
    return json.loads(result.stdout.strip().splitlines()[-1])


def _loop_role(duration: float, priority: int):
    """Inside the child process: start both programs, read simulate_arm's diagnostics."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from diagnostic_msgs.msg import DiagnosticArray

    namespace = f'/bench_sim_{os.getpid()}'
    logs = [tempfile.TemporaryFile('w+') for _ in range(2)]
    arm = _start('simulate_arm', namespace,
                 ['-p', f'initial_positions:={Q0}', '-p', 'diagnostics_period:=0.5', '-p',
                  f'realtime_priority:={priority}'], logs[0])
    node = _start('inverse_dynamics_node', namespace, [], logs[1])
    context = rclpy.Context()
    rclpy.init(context=context)
    listener = rclpy.create_node('bench_sim_listener', context=context)
    statuses = []
    lock = threading.Lock()

    def keep(message):
        for status in message.status:
            if status.name == f'{namespace}/simulate_arm: simulated arm':
                with lock:
                    statuses.append((time.monotonic(), {value.key: value.value
                                                        for value in status.values}))

    listener.create_subscription(DiagnosticArray, '/diagnostics', keep,
                                 QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()

    def latest():
        with lock:
            return statuses[-1] if statuses else None

    try:
        deadline = time.monotonic() + READY_TIMEOUT
        while time.monotonic() < deadline:
            status = latest()
            if status is not None and status[1].get('held') == 'False':
                break
            time.sleep(0.1)
        else:
            for stream in logs:
                stream.seek(0)
            raise RuntimeError('the node never released the arm: '
                               + ''.join(stream.read()[-1500:] for stream in logs))
        time.sleep(WARMUP)
        first = latest()
        time.sleep(duration)
        last = latest()
    finally:
        _stop(node)
        _stop(arm)
        executor.shutdown()
        # Before the interpreter exits: a thread still spinning then aborts the process
        # ("terminate called without an active exception").
        spinner.join(READY_TIMEOUT)
        listener.destroy_node()
        context.try_shutdown()
    steps = int(last[1]['steps']) - int(first[1]['steps'])
    misses = int(last[1]['deadline_misses']) - int(first[1]['deadline_misses'])
    simulated = float(last[1]['simulated_time_s']) - float(first[1]['simulated_time_s'])
    print(json.dumps({
        'sim_deadline_miss_ratio': misses / steps if steps else 1.0,
        'sim_deadline_misses': misses,
        'sim_steps': steps,
        'sim_window_s': round(last[0] - first[0], 3),
        'sim_real_time_factor': round(simulated / (last[0] - first[0]), 4),
        'sim_resyncs': int(last[1]['resyncs']) - int(first[1]['resyncs']),
        'sim_late_max_us': float(last[1]['late_max_us']),
        'sim_step_time_mean_us': float(last[1]['step_time_mean_us']),
        'sim_command_timeouts': int(last[1]['commands.timeouts']),
    }))


def run(duration: float = 30.0, rounds: int = 15, log=print):
    """
    Run the three parts; return the summary.

    :param duration: the closed loop's measured window [s] (a third of it for the loop with
        normal scheduling).
    :param rounds: the step timing's interleaved rounds.
    :param log: a function for progress lines.
    :return: the figures (JSON-serialisable).
    """
    summary = step_times(rounds)
    log(f'  step timed: {summary["sim_step_us"]} us per step')
    summary.update(closed_loop(duration, 50, log))
    log(f'  closed loop, SCHED_FIFO: {summary["sim_deadline_misses"]} deadline misses in '
        f'{summary["sim_steps"]} steps')
    normal = closed_loop(max(duration / 3.0, 1.0), 0, log)
    summary['sim_deadline_miss_ratio_normal'] = normal['sim_deadline_miss_ratio']
    summary['sim_steps_normal'] = normal['sim_steps']
    return summary


def format_table(summary) -> str:
    """Return the figures as a table."""
    rows = [
        ('SimulatedArm.step, seed arm, RK4 [us]', f'{summary["sim_step_us"]:.1f}'),
        ('mj_step alone [us]', f'{summary["sim_mj_step_us"]:.1f}'),
        ('closed loop at 1 kHz, SCHED_FIFO: steps', f'{summary["sim_steps"]}'),
        ('  deadline misses (ratio)', f'{summary["sim_deadline_misses"]} '
                                      f'({summary["sim_deadline_miss_ratio"]:.5f})'),
        ('  latest finish past a deadline [us]', f'{summary["sim_late_max_us"]:.0f}'),
        ('  real-time factor', f'{summary["sim_real_time_factor"]:.4f}'),
        ('  resynchronizations, command timeouts', f'{summary["sim_resyncs"]}, '
                                                   f'{summary["sim_command_timeouts"]}'),
        ('  step + publish, mean of the last period [us]',
         f'{summary["sim_step_time_mean_us"]:.1f}'),
        ('the same, normal scheduling: misses (ratio)',
         f'{summary["sim_steps_normal"]} steps ({summary["sim_deadline_miss_ratio_normal"]:.5f})'),
    ]
    return '\n'.join(f'{name:<48}{value:>16}' for name, value in rows)


def main(argv=None):
    """Run the benchmark, or one of its roles."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--role', choices=('all', 'loop'), default='all')
    parser.add_argument('--duration', type=float, default=30.0)
    parser.add_argument('--rounds', type=int, default=15)
    parser.add_argument('--priority', type=int, default=50, help=argparse.SUPPRESS)
    arguments = parser.parse_args(argv)
    if arguments.role == 'loop':
        _loop_role(arguments.duration, arguments.priority)
        return 0
    summary = run(arguments.duration, arguments.rounds)
    print(format_table(summary))
    print('BENCH_JSON ' + json.dumps(summary, sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
