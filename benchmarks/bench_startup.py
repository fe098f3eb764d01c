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
Start-up benchmark: node start to its first joint_torques, and compute_torques, cold and warm.

*Cold* is the first run after an install: numba's disk cache is empty (``NUMBA_CACHE_DIR``
points at a new empty directory, so the cache next to the package is neither used nor
touched), and every kernel the program calls compiles. *Warm* is the next run, on that cache.

The node: a probe process (rclpy) publishes the seed robot's JointState on ``joint_states``
(100 Hz until the first answer, then 1 kHz); when it is ready, the node's console script
starts, and ``node_first_torque_*_s`` is the time from starting the node to the probe's
receipt of its first ``joint_torques`` message (``time.monotonic``, one clock for both
processes). The probe then holds 1 kHz for ``hold`` seconds, after which the node's resident
memory (VmRSS) is read: ``node_rss_mb`` (warm run) and ``node_rss_cold_mb``. compute_torques:
the wall time of the console script on the seed robot at one state, and its peak RSS.

DDS discovery stays on this machine: every process started here gets
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and this benchmark's ROS_DOMAIN_ID (default 38).
Targets: cold <= 20 s, warm <= 1.5 s.

Run: ``python benchmarks/bench_startup.py [--hold 10] [--rounds 1]``.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

from bench_node import process_cpu_seconds, process_rss_mb

BENCHMARK_DIRECTORY = os.path.dirname(os.path.abspath(__file__))
REPOSITORY = os.path.dirname(BENCHMARK_DIRECTORY)
PARAMS_FILE = os.path.join(REPOSITORY, 'config', 'seed_robot.yaml')
JOINT_NAMES = tuple(f'joint{i}' for i in range(1, 7))
SEED_POSITION = (0.8727, 0.5236, 0.15, 1.5708, -0.5236, 0.1745)
DOMAIN_ID = 38
WAIT_RATE = 100.0    # [Hz] publishing until the first answer
HOLD_RATE = 1000.0   # [Hz] afterwards, for the RSS reading
TIMEOUT = 180.0      # [s] for one start, compile included, on a busy machine


def environment(domain_id, cache_directory=None):
    """
    Return a copy of the environment for a process of this benchmark.

    :param domain_id: its ROS_DOMAIN_ID.
    :param cache_directory: numba's cache directory (None: the cache next to the package).
    :return: a dictionary for ``subprocess.Popen(env=...)``.
    """
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(domain_id)  # any domain (the tests pass theirs), not 31..39 only
    env['PYTHONUNBUFFERED'] = '1'
    if cache_directory is not None:
        env['NUMBA_CACHE_DIR'] = cache_directory
    return env


def _console_script(name, module):
    script = os.path.join(os.path.dirname(sys.executable), name)
    if os.path.exists(script):
        return [script]
    return [sys.executable, '-c', f'import sys; from {module} import main; sys.exit(main())']


def node_command():
    """Return the command line of the node as shipped, on the seed robot."""
    return (_console_script('inverse_dynamics_node', 'inverse_dynamics.tools.cli') +
            ['--ros-args', '--params-file', PARAMS_FILE])


def compute_torques_command():
    """Return the command line of compute_torques on the seed robot at its seed position."""
    return (_console_script('compute_torques', 'inverse_dynamics.tools.compute_torques') +
            ['--params-file', PARAMS_FILE,
             '--position=' + ','.join(str(value) for value in SEED_POSITION)])


# ---------------------------------------------------------------------------------------------
# Probe (its own process: ``bench_startup.py --role probe``)


def probe(hold, timeout):
    """
    Publish JointState, print READY, FIRST <monotonic time> and HELD <received>; return 0.

    :param hold: seconds at 1 kHz after the first answer.
    :param timeout: seconds to wait for the first answer.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bench_startup_probe', context=context)
    publisher = node.create_publisher(JointState, 'joint_states', 100)
    received = []

    def on_torques(message):
        received.append(time.monotonic())

    node.create_subscription(JointState, 'joint_torques', on_torques,
                             QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    message = JointState()
    message.name = list(JOINT_NAMES)
    message.position = list(SEED_POSITION)
    message.velocity = [0.1] * len(JOINT_NAMES)

    def publish_until(rate, condition, deadline):
        period = 1.0 / rate
        next_time = time.monotonic()
        while not condition() and time.monotonic() < deadline:
            message.header.stamp.sec, message.header.stamp.nanosec = divmod(
                time.time_ns(), 1_000_000_000)
            publisher.publish(message)
            next_time = max(next_time + period, time.monotonic() - 5 * period)
            while True:
                remaining = next_time - time.monotonic()
                if remaining <= 0.0:
                    break
                executor.spin_once(timeout_sec=remaining)

    print('READY', flush=True)
    publish_until(WAIT_RATE, lambda: bool(received), time.monotonic() + timeout)
    if not received:
        print('TIMEOUT', flush=True)
    else:
        print(f'FIRST {received[0]:.6f}', flush=True)
        count = len(received)
        publish_until(HOLD_RATE, lambda: False, time.monotonic() + hold)
        print(f'HELD {len(received) - count}', flush=True)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    return 0


# ---------------------------------------------------------------------------------------------
# Orchestration (this process never starts rclpy itself)


def _stop(process):
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    return process.returncode


def node_start(cache_directory, hold=10.0, domain_id=DOMAIN_ID, timeout=TIMEOUT):
    """
    Start the node once against a ready probe; return its start-up figures.

    :param cache_directory: numba's cache directory for the node (None: the package's).
    :param hold: seconds at 1 kHz before its RSS is read.
    :param domain_id: the ROS_DOMAIN_ID of the probe and the node.
    :param timeout: seconds to wait for the first answer.
    :return: {'first_torque_s', 'rss_mb', 'held_replies', 'exit_code', 'output'} (the node's
        output, its last 4000 characters), or with 'error' set.
    """
    probe_process = subprocess.Popen(
        [sys.executable, os.path.abspath(__file__), '--role', 'probe', '--hold', str(hold),
         '--timeout', str(timeout)], env=environment(domain_id), stdout=subprocess.PIPE,
        text=True)
    log = tempfile.TemporaryFile(mode='w+')
    node = None
    result = {}
    try:
        if probe_process.stdout.readline().strip() != 'READY':
            return {'error': 'the probe did not start'}
        started = time.monotonic()
        node = subprocess.Popen(node_command(), env=environment(domain_id, cache_directory),
                                stdout=log, stderr=subprocess.STDOUT)
        line = probe_process.stdout.readline().split()
        if not line or line[0] != 'FIRST':
            result['error'] = f'no joint_torques within {timeout:.0f} s'
        else:
            result['first_torque_s'] = float(line[1]) - started
            result['cpu_s'] = process_cpu_seconds(node.pid)
            line = probe_process.stdout.readline().split()
            result['rss_mb'] = process_rss_mb(node.pid)
            result['held_replies'] = int(line[1]) if line and line[0] == 'HELD' else None
    finally:
        try:  # it leaves by itself after HELD
            probe_process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            _stop(probe_process)
        if node is not None:
            result['exit_code'] = _stop(node)
        log.seek(0)
        result['output'] = log.read()[-4000:]
    return result


def compute_torques_run(cache_directory):
    """
    Run compute_torques once; return its wall time [s], peak RSS [MB] and exit code.

    :param cache_directory: numba's cache directory (None: the package's).
    """
    started = time.monotonic()
    process = subprocess.Popen(compute_torques_command(), env=environment(DOMAIN_ID,
                                                                          cache_directory),
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _, status, usage = os.wait4(process.pid, 0)
    elapsed = time.monotonic() - started
    process.returncode = os.waitstatus_to_exitcode(status)
    stderr = process.stderr.read()
    process.stderr.close()
    return {'seconds': elapsed, 'cpu_s': usage.ru_utime + usage.ru_stime,
            'rss_mb': usage.ru_maxrss / 1024.0,
            'exit_code': process.returncode, 'stderr': stderr[-2000:]}


def run(hold=10.0, rounds=1, cold=True, domain_id=DOMAIN_ID, log=print):
    """
    Measure the node's and compute_torques' start-up, cold and warm.

    :param hold: seconds at 1 kHz before the node's RSS is read.
    :param rounds: cold/warm pairs per program (the medians count).
    :param cold: also measure cold starts (each compiles in an empty cache of its own).
    :param domain_id: the ROS_DOMAIN_ID of the node runs.
    :param log: called with progress lines.
    :return: the summary figures (keys ``node_first_torque_cold_s``,
        ``node_first_torque_warm_s``, ``node_rss_mb``, ``node_rss_cold_mb``,
        ``compute_torques_cold_s``, ``compute_torques_warm_s``, ``compute_torques_rss_mb``, the
        CPU seconds of each as ``..._cpu_s``) and 'errors'.
    """
    runs = {key: [] for key in ('node_cold', 'node_warm', 'compute_cold', 'compute_warm')}
    errors = []
    for number in range(rounds):
        with tempfile.TemporaryDirectory(prefix='numba-cache-') as directory:
            # warm without cold: the cache next to the package, as a user's second start
            cache = directory if cold else None
            for phase in (('cold', 'warm') if cold else ('warm',)):
                log(f'  round {number + 1}/{rounds}: node, {phase}')
                result = node_start(cache, hold, domain_id)
                if 'error' in result or result.get('exit_code') != 0:
                    errors.append(f'node {phase}: {result.get("error", "exit code")} '
                                  f'{result.get("exit_code")}: {result["output"][-500:]}')
                runs[f'node_{phase}'].append(result)
        with tempfile.TemporaryDirectory(prefix='numba-cache-') as directory:
            cache = directory if cold else None
            for phase in (('cold', 'warm') if cold else ('warm',)):
                log(f'  round {number + 1}/{rounds}: compute_torques, {phase}')
                result = compute_torques_run(cache)
                if result['exit_code'] != 0:
                    errors.append(f'compute_torques {phase}: exit code {result["exit_code"]}: '
                                  f'{result["stderr"][-500:]}')
                runs[f'compute_{phase}'].append(result)

    def median(label, key):
        values = sorted(result[key] for result in runs[label]
                        if result.get(key) is not None)
        return values[len(values) // 2] if values else None

    return {
        'node_first_torque_cold_s': median('node_cold', 'first_torque_s'),
        'node_first_torque_warm_s': median('node_warm', 'first_torque_s'),
        'node_rss_mb': median('node_warm', 'rss_mb'),
        'node_rss_cold_mb': median('node_cold', 'rss_mb'),
        'compute_torques_cold_s': median('compute_cold', 'seconds'),
        'compute_torques_warm_s': median('compute_warm', 'seconds'),
        'compute_torques_rss_mb': median('compute_warm', 'rss_mb'),
        # CPU seconds to the same points: what the machine's other load does not change
        'node_first_torque_cold_cpu_s': median('node_cold', 'cpu_s'),
        'node_first_torque_warm_cpu_s': median('node_warm', 'cpu_s'),
        'compute_torques_cold_cpu_s': median('compute_cold', 'cpu_s'),
        'compute_torques_warm_cpu_s': median('compute_warm', 'cpu_s'),
        'startup_load_average': ' '.join(f'{value:.2f}' for value in os.getloadavg()),
        'startup_hold_s': hold,
        'startup_rounds': rounds,
        'errors': errors,
    }


def _cell(value, form):
    return '-' if value is None else format(value, form)


def format_table(summary):
    """
    Return the start-up figures as text.

    :param summary: what :func:`run` returned.
    """
    lines = [f'{"":<44}{"cold":>9}{"warm":>9}',
             f'{"node start -> first joint_torques [s]":<44}'
             f'{_cell(summary["node_first_torque_cold_s"], ".2f"):>9}'
             f'{_cell(summary["node_first_torque_warm_s"], ".2f"):>9}',
             f'{"node RSS after %g s at 1 kHz [MB]" % summary["startup_hold_s"]:<44}'
             f'{_cell(summary["node_rss_cold_mb"], ".0f"):>9}'
             f'{_cell(summary["node_rss_mb"], ".0f"):>9}',
             f'{"  its CPU time (user + system) [s]":<44}'
             f'{_cell(summary["node_first_torque_cold_cpu_s"], ".2f"):>9}'
             f'{_cell(summary["node_first_torque_warm_cpu_s"], ".2f"):>9}',
             f'{"compute_torques, one state [s]":<44}'
             f'{_cell(summary["compute_torques_cold_s"], ".2f"):>9}'
             f'{_cell(summary["compute_torques_warm_s"], ".2f"):>9}',
             f'{"  its CPU time (user + system) [s]":<44}'
             f'{_cell(summary["compute_torques_cold_cpu_s"], ".2f"):>9}'
             f'{_cell(summary["compute_torques_warm_cpu_s"], ".2f"):>9}',
             f'(median of {summary["startup_rounds"]} round(s); cold: an empty numba cache; '
             f'load average at the end {summary["startup_load_average"]})']
    lines += [f'  ! {error.splitlines()[0][:200]}' for error in summary['errors']]
    return '\n'.join(lines)


def main(argv=None):
    """Run the benchmark (or its probe) and print the table and the STARTUP_JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--role', choices=('benchmark', 'probe'), default='benchmark')
    parser.add_argument('--hold', type=float, default=10.0,
                        help='seconds at 1 kHz before the RSS reading')
    parser.add_argument('--rounds', type=int, default=1)
    parser.add_argument('--timeout', type=float, default=TIMEOUT)
    parser.add_argument('--warm-only', action='store_true',
                        help='skip the cold starts (use the cache next to the package)')
    arguments = parser.parse_args(argv)
    if arguments.role == 'probe':
        return probe(arguments.hold, arguments.timeout)
    summary = run(arguments.hold, arguments.rounds, cold=not arguments.warm_only)
    print(format_table(summary))
    print('STARTUP_JSON ' + json.dumps(summary))
    return 0


if __name__ == '__main__':
    sys.exit(main())
