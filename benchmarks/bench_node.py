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
End-to-end benchmark: the inverse_dynamics node against a null relay, over DDS.

Every party is a separate process. A *target* (the real node, run as the console script with
``--params-file config/seed_robot.yaml``, or ``null_relay.py``) answers JointState on
``joint_states`` with JointState on ``joint_torques``. A *driver* process publishes JointState
at a fixed rate from a thread with absolute deadlines and records, per message, the time from
publish to receipt of the ``joint_torques`` message carrying the same header stamp
(``time.perf_counter_ns`` in the driver, so both ends of each latency use one clock). Around
the measured window the driver reads the target's CPU time (utime + stime of
``/proc/<pid>/stat``, all threads) and resident memory (VmRSS of ``/proc/<pid>/status``).

Relay and node runs are interleaved in segments (relay, node, node, relay, ...) so that noise
from other work on the machine hits both alike; ratios node / relay are the figures to trust.
A third target in the same segments, *observer*, is the node with ``external_torques`` on: the
JointStates carry efforts (as a torque-sensing driver's do), and its driver also subscribes to
``external_torques`` (the estimates it receives are counted), so the observer's step and its
two extra outputs are paid in full.

DDS discovery stays on this machine: every process started here gets
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a ROS_DOMAIN_ID of its own (31..39), so a
benchmark never talks to a test run or to another benchmark.

Run: ``python benchmarks/bench_node.py [--duration 30] [--segments 6] [--rates ...]``.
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
from spinning import EXECUTOR_KINDS

BENCHMARK_DIRECTORY = os.path.dirname(os.path.abspath(__file__))
REPOSITORY = os.path.dirname(BENCHMARK_DIRECTORY)
PARAMS_FILE = os.path.join(REPOSITORY, 'config', 'seed_robot.yaml')
JOINT_NAMES = tuple(f'joint{i}' for i in range(1, 7))
DOMAIN_IDS = tuple(range(31, 40))
DEFAULT_RATES = (250, 500, 1000, 2000, 4000)
SATURATED_LOSS = 0.05  # a sweep target losing more than this has no use for higher rates
READY_TIMEOUT = 60.0   # [s] numba loading its cache and DDS discovery, on a busy machine
DRAIN_TIME = 0.5       # [s] wait for late replies after the last message
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')


def ros_environment(domain_id):
    """
    Return a copy of the environment for a process that starts rclpy.

    :param domain_id: the ROS_DOMAIN_ID to use (31..39 are this benchmark's).
    :return: a dictionary for ``subprocess.Popen(env=...)``.
    """
    if domain_id not in DOMAIN_IDS:
        raise ValueError(f'domain id must be one of {DOMAIN_IDS[0]}..{DOMAIN_IDS[-1]}, '
                         f'got {domain_id}')
    environment = dict(os.environ)
    environment['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    environment['ROS_DOMAIN_ID'] = str(domain_id)
    environment['PYTHONUNBUFFERED'] = '1'
    return environment


def process_cpu_seconds(pid):
    """
    Return the CPU time a process has used so far, all threads, user plus system [s].

    :param pid: the process id.
    :return: seconds, or None if the process is gone.
    """
    try:
        with open(f'/proc/{pid}/stat') as stream:
            fields = stream.read().rsplit(')', 1)[1].split()
    except OSError:
        return None
    # fields[0] is the state (field 3 of proc(5)); utime and stime are fields 14 and 15.
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def process_rss_mb(pid):
    """
    Return the resident set size of a process [MB, 2^20 bytes].

    :param pid: the process id.
    :return: megabytes, or None if the process is gone.
    """
    try:
        with open(f'/proc/{pid}/status') as stream:
            for line in stream:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


# ---------------------------------------------------------------------------------------------
# Driver (runs in its own process: ``bench_node.py --role driver``)


class _Recorder:
    """Publish times by header stamp, and receipt times of the matching replies."""

    def __init__(self, capacity):
        self.index_of_stamp = {}
        self.published = np.zeros(capacity, dtype=np.int64)
        self.received = np.zeros(capacity, dtype=np.int64)
        self.replies = 0
        self.unmatched = 0
        self.malformed = 0

    def on_reply(self, message):
        now = time.perf_counter_ns()
        stamp = message.header.stamp
        index = self.index_of_stamp.get(stamp.sec * 1_000_000_000 + stamp.nanosec)
        if index is None:
            self.unmatched += 1
            return
        if len(message.effort) != len(JOINT_NAMES):
            self.malformed += 1
        if self.received[index] == 0:
            self.received[index] = now
            self.replies += 1


def _joint_state(message_type, stamp_ns, seconds):
    message = message_type()
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    message.name = list(JOINT_NAMES)
    # a smooth motion around the seed state; joint3 is prismatic [m], the others revolute [rad]
    phase = 2.0 * np.pi * 0.5 * seconds
    base = np.array([0.8727, 0.5236, 0.15, 1.5708, -0.5236, 0.1745])
    amplitude = np.array([0.3, 0.2, 0.05, 0.4, 0.3, 0.5])
    message.position = (base + amplitude * np.sin(phase)).tolist()
    message.velocity = (amplitude * np.pi * np.cos(phase)).tolist()
    message.effort = (5.0 * amplitude * np.cos(phase)).tolist()  # [N m | N], a driver's
    return message


def drive(rate, duration, warmup, executor_kind, target_pid, ready_timeout=READY_TIMEOUT,
          observe=False):
    """
    Publish JointState at ``rate`` and time the replies; run inside the driver process.

    :param rate: messages per second [Hz].
    :param duration: length of the measured window [s].
    :param warmup: publishing time before the window, not counted [s].
    :param executor_kind: the driver's executor, one of ``spinning.EXECUTOR_KINDS``.
    :param target_pid: the process id of the target, for CPU and memory readings.
    :param ready_timeout: how long to wait for the first reply [s].
    :param observe: also subscribe to ``external_torques`` and count what arrives.
    :return: a dictionary of results (JSON-serialisable).
    """
    import rclpy
    from rclpy.qos import qos_profile_sensor_data
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from spinning import make_executor
    from spinning import spin as spin_executor

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bench_driver', context=context)
    publisher = node.create_publisher(JointState, 'joint_states', qos_profile_sensor_data)
    period = 1.0 / rate
    warmup_count = int(round(warmup * rate))
    window_count = int(round(duration * rate))
    recorder = _Recorder(warmup_count + window_count + int(ready_timeout * 50) + 16)
    node.create_subscription(JointState, 'joint_torques', recorder.on_reply,
                             QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    estimates = [0]
    if observe:
        def count_estimate(message):
            estimates[0] += 1

        node.create_subscription(JointState, 'external_torques', count_estimate,
                                 QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    executor = make_executor(executor_kind, context)
    executor.add_node(node)
    spin_errors = []
    # Set before the teardown: what the executor raises then is no failure of the measurement
    # (shutting an EventsExecutor down while spin_once runs raises "Attempt to spin an
    # already-spinning Executor" in the spinning thread).
    closing = threading.Event()

    def spin():
        try:
            spin_executor(executor_kind, executor, context)
        except Exception as error:  # noqa: B902 - reported, the main thread decides
            if context.ok() and not closing.is_set():
                spin_errors.append(repr(error))

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    result = {'rate_hz': rate, 'executor': executor_kind}
    sequence = [0]
    last_stamp = [0]

    def publish_one():
        stamp = max(time.time_ns(), last_stamp[0] + 1)
        last_stamp[0] = stamp
        index = sequence[0]
        sequence[0] += 1
        message = _joint_state(JointState, stamp, stamp * 1e-9)
        recorder.index_of_stamp[stamp] = index
        recorder.published[index] = time.perf_counter_ns()
        publisher.publish(message)
        return index

    # Ready: a reply has made the whole round trip (discovery of both directions, node loaded).
    deadline = time.monotonic() + ready_timeout
    started = time.monotonic()
    while recorder.replies == 0 and time.monotonic() < deadline and not spin_errors:
        publish_one()
        time.sleep(0.02)
    result['ready_s'] = time.monotonic() - started
    if recorder.replies == 0:
        result['error'] = (f'no reply within {ready_timeout:.0f} s'
                           + (f' (spin failed: {spin_errors[0]})' if spin_errors else ''))
        cpu = process_cpu_seconds(target_pid)
        time.sleep(1.0)
        after = process_cpu_seconds(target_pid)
        if cpu is not None and after is not None:
            result['idle_cpu_percent'] = 100.0 * (after - cpu)
        closing.set()
        _close(rclpy, context, executor, node, spinner)
        return result
    time.sleep(0.2)

    slips = 0

    def publish_for(count):
        nonlocal slips
        first = None
        next_time = time.perf_counter()
        for _ in range(count):
            now = time.perf_counter()
            if next_time > now:
                time.sleep(next_time - now)
            elif now - next_time > 5 * period:
                slips += 1   # the driver fell behind; restart the schedule instead of bursting
                next_time = now
            index = publish_one()
            first = index if first is None else first
            next_time += period
        return first

    publish_for(warmup_count)
    estimates_before = estimates[0]
    cpu_before = process_cpu_seconds(target_pid)
    rss_before = process_rss_mb(target_pid)
    window_started = time.perf_counter()
    first = publish_for(window_count)
    window_seconds = time.perf_counter() - window_started
    cpu_after = process_cpu_seconds(target_pid)
    rss_after = process_rss_mb(target_pid)
    last = sequence[0]
    time.sleep(DRAIN_TIME)
    estimates_received = estimates[0] - estimates_before
    closing.set()
    _close(rclpy, context, executor, node, spinner)

    published = recorder.published[first:last]
    received = recorder.received[first:last]
    got = received > 0
    latencies = (received[got] - published[got]) / 1e3
    intervals = np.diff(published) / 1e3
    result.update({
        'sent': int(last - first),
        'received': int(got.sum()),
        'window_s': window_seconds,
        'achieved_rate_hz': (last - first) / window_seconds,
        'publish_interval_p99_us': float(np.percentile(intervals, 99)) if intervals.size else 0,
        'schedule_slips': slips,
        'unmatched_replies': recorder.unmatched,
        'malformed_replies': recorder.malformed,
        'latencies_us': np.round(latencies, 1).tolist(),
        'cpu_seconds': (cpu_after - cpu_before
                        if cpu_before is not None and cpu_after is not None else None),
        'rss_before_mb': rss_before,
        'rss_after_mb': rss_after,
    })
    if observe:
        result['estimates_received'] = estimates_received
    if spin_errors:
        result['error'] = f'spin failed: {spin_errors[0]}'
    return result


def _close(rclpy, context, executor, node, spinner):
    def close():
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown(context=context)

    # A broken executor can block its own shutdown; the results are in hand by now, so give it
    # a few seconds and move on (main() leaves with os._exit).
    closer = threading.Thread(target=close, daemon=True)
    closer.start()
    closer.join(timeout=3.0)
    spinner.join(timeout=2.0)


# ---------------------------------------------------------------------------------------------
# Orchestration (this process never starts rclpy itself)


def node_command(executor_kind='node', observer=False):
    """
    Return the command line that starts the real node.

    :param executor_kind: ``node`` for the console script as shipped (the executor node.py
        chooses), ``single`` or ``events`` to spin the node's class in ``node_runner.py``.
    :param observer: switch the external-torque observer on (``external_torques:=true``).
    :return: a list of arguments for ``subprocess.Popen``.
    """
    ros_arguments = ['--ros-args', '--params-file', PARAMS_FILE]
    if observer:
        ros_arguments += ['-p', 'external_torques:=true']
    if executor_kind == 'node':
        script = os.path.join(os.path.dirname(sys.executable), 'inverse_dynamics_node')
        if os.path.exists(script):
            return [script] + ros_arguments
        return [sys.executable, '-c',
                'import sys; from inverse_dynamics.node.inverse_dynamics_node import main; '
                'sys.exit(main())'
                ] + ros_arguments
    return [sys.executable, os.path.join(BENCHMARK_DIRECTORY, 'node_runner.py'),
            '--executor', executor_kind] + ros_arguments


def relay_command(executor_kind='single'):
    """
    Return the command line that starts the null relay.

    :param executor_kind: one of ``spinning.EXECUTOR_KINDS``.
    :return: a list of arguments for ``subprocess.Popen``.
    """
    return [sys.executable, os.path.join(BENCHMARK_DIRECTORY, 'null_relay.py'),
            '--executor', executor_kind]


class Target:
    """A running node or relay process on a domain of its own."""

    def __init__(self, label, command, domain_id):
        self.label = label
        self.domain_id = domain_id
        self.log = tempfile.TemporaryFile(mode='w+')
        self.process = subprocess.Popen(command, env=ros_environment(domain_id),
                                        stdout=self.log, stderr=subprocess.STDOUT)
        self.exit_code = None

    @property
    def pid(self):
        """Return the target's process id."""
        return self.process.pid

    def alive(self):
        """Return whether the process still runs."""
        return self.process.poll() is None

    def output(self, limit=2000):
        """Return the last ``limit`` characters the process wrote (stdout and stderr)."""
        self.log.flush()
        self.log.seek(0)
        return self.log.read()[-limit:]

    def stop(self):
        """Stop with SIGINT (as Ctrl-C would), escalating if it does not exit; return the code."""
        if self.alive():
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.exit_code = self.process.returncode
        return self.exit_code


def run_driver(target, rate, duration, warmup=1.0, executor_kind='single',
               ready_timeout=READY_TIMEOUT, observe=False):
    """
    Run one driver process against a running target and return its result.

    :param target: the :class:`Target`.
    :param rate: publishing rate [Hz].
    :param duration: measured window [s].
    :param warmup: unmeasured lead-in [s].
    :param executor_kind: the driver's executor, one of ``spinning.EXECUTOR_KINDS``.
    :param ready_timeout: how long the driver waits for the first reply [s].
    :param observe: the driver also subscribes to the target's ``external_torques``.
    :return: the driver's result dictionary, with ``error`` set if something failed.
    """
    if not target.alive():
        return {'error': f'{target.label} exited with {target.process.returncode}: '
                         f'{target.output()}', 'rate_hz': rate}
    command = [sys.executable, os.path.abspath(__file__), '--role', 'driver',
               '--rate', str(rate), '--duration', str(duration), '--warmup', str(warmup),
               '--executor', executor_kind, '--target-pid', str(target.pid),
               '--ready-timeout', str(ready_timeout)] + (['--observe'] if observe else [])
    timeout = ready_timeout + warmup + duration + 30
    try:
        completed = subprocess.run(command, env=ros_environment(target.domain_id),
                                   capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {'error': f'driver timed out after {timeout:.0f} s', 'rate_hz': rate}
    for line in completed.stdout.splitlines():
        if line.startswith('DRIVER_JSON '):
            return json.loads(line[len('DRIVER_JSON '):])
    return {'error': f'driver failed ({completed.returncode}): {completed.stderr[-2000:]}',
            'rate_hz': rate}


def summarize(runs):
    """
    Merge driver results (segments of one target) into one set of figures.

    :param runs: driver result dictionaries.
    :return: sent, received, loss, latency percentiles [us], CPU [%], RSS [MB] and errors.
    """
    good = [run for run in runs if 'sent' in run]
    errors = [run['error'] for run in runs if 'error' in run]
    summary = {'errors': errors}
    if not good:
        summary.update({'sent': 0, 'received': 0, 'loss': None})
        for run in runs:
            if 'idle_cpu_percent' in run:
                summary['idle_cpu_percent'] = run['idle_cpu_percent']
        return summary
    latencies = np.concatenate([np.asarray(run['latencies_us'], dtype=float) for run in good])
    sent = sum(run['sent'] for run in good)
    received = sum(run['received'] for run in good)
    cpu = [run['cpu_seconds'] for run in good if run['cpu_seconds'] is not None]
    window = sum(run['window_s'] for run in good if run['cpu_seconds'] is not None)
    summary.update({
        'sent': sent,
        'received': received,
        'loss': (sent - received) / sent if sent else None,
        'p50_us': float(np.percentile(latencies, 50)) if latencies.size else None,
        'p99_us': float(np.percentile(latencies, 99)) if latencies.size else None,
        'max_us': float(latencies.max()) if latencies.size else None,
        'cpu_percent': 100.0 * sum(cpu) / window if window else None,
        'achieved_rate_hz': sent / sum(run['window_s'] for run in good),
        'schedule_slips': sum(run['schedule_slips'] for run in good),
        'malformed_replies': sum(run['malformed_replies'] for run in good),
    })
    if all('estimates_received' in run for run in good):
        summary['estimates_received'] = sum(run['estimates_received'] for run in good)
    rss = [(run['rss_before_mb'], run['rss_after_mb']) for run in good
           if run['rss_before_mb'] is not None and run['rss_after_mb'] is not None]
    if rss:
        summary['rss_start_mb'] = rss[0][0]
        summary['rss_end_mb'] = rss[-1][1]
        summary['rss_growth_mb'] = rss[-1][1] - rss[0][0]
    return summary


def _ratio(numerator, denominator):
    if numerator is None or not denominator:
        return None
    return numerator / denominator


def _node_available():
    try:
        import importlib.util
        return importlib.util.find_spec('inverse_dynamics.node.inverse_dynamics_node') is not None
    except ImportError:
        return False


def run(duration=30.0, segments=6, rates=DEFAULT_RATES, sweep_duration=3.0,
        executor_duration=5.0, include_node=None, driver_executor='events_once',
        relay_executor='events_once', log=print, include_observer=True):
    """
    Run the end-to-end benchmark: 1 kHz interleaved, rate sweep, executor comparison.

    :param duration: measured time per target at 1 kHz, split into ``segments`` [s].
    :param segments: number of relay/node alternations at 1 kHz.
    :param rates: the sweep's rates [Hz], ascending; a target leaves the sweep once it loses
        more than ``SATURATED_LOSS`` of its messages.
    :param sweep_duration: measured time per sweep point [s].
    :param executor_duration: measured time per executor combination [s]; 0 skips them.
    :param include_node: run the real node (default: if
        ``inverse_dynamics.node.inverse_dynamics_node`` exists).
    :param driver_executor: the drivers' executor (the lightest leaves most CPU to the target).
    :param relay_executor: the null relay's executor; match the node's for a fair floor.
    :param log: called with progress lines.
    :param include_observer: with the node, also the node with its observer on in the 1 kHz
        segments (not in the sweep nor the executor comparison).
    :return: {'main': {...}, 'sweep': [...], 'executors': [...], 'summary': {...}}.
    """
    include_node = _node_available() if include_node is None else include_node
    report = {'main': {}, 'sweep': [], 'executors': [], 'exit_codes': {},
              'settings': {'driver_executor': driver_executor, 'relay_executor': relay_executor,
                           'duration_s': duration, 'segments': segments}}
    targets = {'relay': Target('null relay', relay_command(relay_executor), DOMAIN_IDS[0])}
    if include_node:
        targets['node'] = Target('inverse_dynamics node', node_command(), DOMAIN_IDS[1])
        if include_observer:
            targets['observer'] = Target('node with external_torques',
                                         node_command(observer=True), DOMAIN_IDS[-1])
    runs = {label: [] for label in targets}
    try:
        segment_time = duration / segments
        for segment in range(segments):
            order = list(targets) if segment % 2 == 0 else list(reversed(list(targets)))
            for label in order:
                log(f'  1 kHz segment {segment + 1}/{segments}: {label} ({segment_time:.0f} s)')
                runs[label].append(run_driver(targets[label], 1000, segment_time, 1.0,
                                              driver_executor))
        report['main'] = {label: summarize(results) for label, results in runs.items()}

        saturated = set()
        for step, rate in enumerate(rates):
            order = list(targets) if step % 2 == 0 else list(reversed(list(targets)))
            for label in order:
                if label in saturated or label == 'observer':
                    continue
                log(f'  sweep {rate} Hz: {label}')
                point = summarize([run_driver(targets[label], rate, sweep_duration, 0.5,
                                              driver_executor)])
                point.update({'target': label, 'rate_hz': rate})
                report['sweep'].append(point)
                if point['loss'] is None or point['loss'] > SATURATED_LOSS:
                    saturated.add(label)
    finally:
        for label, target in targets.items():
            report['exit_codes'][label] = target.stop()

    if executor_duration > 0:
        # (target, target executor, driver executor, rate); 'node' is the node's own choice
        combinations = [('relay', 'single', driver_executor, 1000),
                        ('relay', 'events_once', driver_executor, 1000),
                        ('relay', 'events', driver_executor, 1000),
                        ('relay', 'single', 'single', 1000)]
        if include_node:
            combinations += [('node', 'node', driver_executor, 1000),
                             ('node', 'single', driver_executor, 1000),
                             ('node', 'node', driver_executor, 2000),
                             ('node', 'single', driver_executor, 2000)]
        for number, (label, target_executor, driver_kind, rate) in enumerate(combinations):
            log(f'  executors: {label} {target_executor}, driver {driver_kind}, {rate} Hz')
            command = (relay_command(target_executor) if label == 'relay'
                       else node_command(target_executor))
            target = Target(label, command, DOMAIN_IDS[2 + number % (len(DOMAIN_IDS) - 2)])
            try:
                point = summarize([run_driver(target, rate, executor_duration, 1.0,
                                              driver_kind, ready_timeout=15.0)])
            finally:
                exit_code = target.stop()
            point.update({'target': label, 'target_executor': target_executor,
                          'driver_executor': driver_kind, 'rate_hz': rate,
                          'exit_code': exit_code})
            report['executors'].append(point)

    relay = report['main'].get('relay', {})
    node = report['main'].get('node', {})
    observer = report['main'].get('observer', {})
    first_loss, lossless = {}, {}
    for label in targets:
        points = [p for p in report['sweep'] if p['target'] == label]
        lossy = [p['rate_hz'] for p in points if p['loss'] is None or p['loss'] > 0]
        first_loss[label] = lossy[0] if lossy else None
        below = [p['rate_hz'] for p in points
                 if p['loss'] == 0 and (not lossy or p['rate_hz'] < lossy[0])]
        lossless[label] = below[-1] if below else None
    report['summary'] = {
        'e2e_loss_1khz': node.get('loss'),
        'e2e_p50_ratio_vs_relay': _ratio(node.get('p50_us'), relay.get('p50_us')),
        'e2e_p99_ratio_vs_relay': _ratio(node.get('p99_us'), relay.get('p99_us')),
        'cpu_ratio_vs_relay': _ratio(node.get('cpu_percent'), relay.get('cpu_percent')),
        'rss_growth_mb': node.get('rss_growth_mb'),
        'e2e_p50_us': node.get('p50_us'),
        'e2e_p99_us': node.get('p99_us'),
        'e2e_max_us': node.get('max_us'),
        'node_cpu_percent_1khz': node.get('cpu_percent'),
        'relay_p50_us': relay.get('p50_us'),
        'relay_p99_us': relay.get('p99_us'),
        'relay_cpu_percent_1khz': relay.get('cpu_percent'),
        'relay_loss_1khz': relay.get('loss'),
        'relay_rss_growth_mb': relay.get('rss_growth_mb'),
        'sweep_first_loss_hz_node': first_loss.get('node'),
        'sweep_first_loss_hz_relay': first_loss.get('relay'),
        'sweep_max_lossless_hz_node': lossless.get('node'),
        'sweep_max_lossless_hz_relay': lossless.get('relay'),
        'observer_cpu_ratio_vs_relay': _ratio(observer.get('cpu_percent'),
                                              relay.get('cpu_percent')),
        'observer_p50_ratio_vs_relay': _ratio(observer.get('p50_us'), relay.get('p50_us')),
        'observer_p99_ratio_vs_relay': _ratio(observer.get('p99_us'), relay.get('p99_us')),
        'observer_loss_1khz': observer.get('loss'),
        'observer_cpu_percent_1khz': observer.get('cpu_percent'),
        'observer_p50_us': observer.get('p50_us'),
        'observer_estimates_share': _ratio(observer.get('estimates_received'),
                                           observer.get('received')),
    }
    for point in report['executors']:
        if point['driver_executor'] != driver_executor:
            continue
        executor = point['target_executor'].replace('node', 'as_shipped')
        prefix = f'executor_{point["target"]}_{executor}_{point["rate_hz"] // 1000}khz'
        for key in ('cpu_percent', 'p50_us', 'p99_us', 'loss'):
            report['summary'][f'{prefix}_{key}'] = point.get(key)
    return report


def _cell(value, form):
    return '-' if value is None else format(value, form)


def format_table(report):
    """
    Return the end-to-end results as a readable table.

    :param report: what :func:`run` returned.
    :return: a multi-line string.
    """
    header = (f'{"":<34}{"Hz":>6}{"sent":>7}{"recv":>7}{"loss":>8}{"p50 us":>9}{"p99 us":>9}'
              f'{"max us":>9}{"CPU %":>7}')

    def row(title, figures):
        line = (f'{title:<34}{_cell(figures.get("achieved_rate_hz"), ".0f"):>6}'
                f'{figures.get("sent", 0):>7}{figures.get("received", 0):>7}'
                f'{_cell(figures.get("loss"), ".4f"):>8}{_cell(figures.get("p50_us"), ".0f"):>9}'
                f'{_cell(figures.get("p99_us"), ".0f"):>9}{_cell(figures.get("max_us"), ".0f"):>9}'
                f'{_cell(figures.get("cpu_percent", figures.get("idle_cpu_percent")), ".1f"):>7}')
        if figures.get('errors'):
            line += '  ! ' + '; '.join(error.splitlines()[0] for error in figures['errors'])[:200]
        return line

    settings = report['settings']
    lines = [f'1 kHz, {settings["duration_s"]:.0f} s per target in {settings["segments"]} '
             f'interleaved segments (driver executor {settings["driver_executor"]}, relay '
             f'executor {settings["relay_executor"]})', header]
    for label, figures in report['main'].items():
        lines.append(row(label, figures))
        if 'rss_growth_mb' in figures:
            lines.append(f'{"":<34}RSS {figures["rss_start_mb"]:.1f} -> '
                         f'{figures["rss_end_mb"]:.1f} MB (growth {figures["rss_growth_mb"]:+.2f})'
                         f', driver schedule slips {figures["schedule_slips"]}')
        if 'estimates_received' in figures:
            lines.append(f'{"":<34}external_torques received: {figures["estimates_received"]}'
                         f' of {figures.get("received", 0)} replies')
    lines += ['', f'rate sweep (a target stops once it loses > {SATURATED_LOSS:.0%})', header]
    for point in report['sweep']:
        lines.append(row(f'{point["target"]} {point["rate_hz"]} Hz', point))
    if report['executors']:
        lines += ['', 'executors (target executor / driver executor, rate; single = '
                  'SingleThreadedExecutor.spin(), events = EventsExecutor.spin(),',
                  '  events_once = EventsExecutor.spin_once() in a loop, as shipped = '
                  'what node.py runs)', header]
        for point in report['executors']:
            executor = point['target_executor'].replace('node', 'as shipped')
            line = row(f'{point["target"]} {executor} / {point["driver_executor"]} '
                       f'{point["rate_hz"] // 1000}k', point)
            if point['exit_code'] != 0:
                line += f'  (exit code {point["exit_code"]} after SIGINT)'
            lines.append(line)
    codes = ', '.join(f'{label} {code}' for label, code in report['exit_codes'].items())
    lines.append(f'exit codes after SIGINT: {codes}')
    return '\n'.join(lines)


def main(argv=None):
    """
    Run the benchmark (or, with ``--role driver``, one driver) and print the results.

    :param argv: command-line arguments (default: ``sys.argv[1:]``).
    :return: the process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--role', choices=('bench', 'driver'), default='bench')
    parser.add_argument('--duration', type=float, default=30.0,
                        help='measured seconds per target at 1 kHz (driver: the window)')
    parser.add_argument('--segments', type=int, default=6,
                        help='relay/node alternations the 1 kHz time is split into')
    parser.add_argument('--rates', type=int, nargs='+', default=list(DEFAULT_RATES),
                        help='sweep rates [Hz], ascending')
    parser.add_argument('--sweep-duration', type=float, default=3.0)
    parser.add_argument('--executor-duration', type=float, default=5.0,
                        help='seconds per executor combination; 0 skips them')
    parser.add_argument('--no-node', action='store_true', help='run the null relay only')
    parser.add_argument('--driver-executor', choices=EXECUTOR_KINDS, default='events_once')
    parser.add_argument('--relay-executor', choices=EXECUTOR_KINDS, default='events_once')
    parser.add_argument('--rate', type=float, default=1000.0, help='driver: rate [Hz]')
    parser.add_argument('--warmup', type=float, default=1.0, help='driver: lead-in [s]')
    parser.add_argument('--executor', choices=EXECUTOR_KINDS, default='single',
                        help='driver: its executor')
    parser.add_argument('--ready-timeout', type=float, default=READY_TIMEOUT,
                        help='driver: wait this long for the first reply [s]')
    parser.add_argument('--target-pid', type=int, default=0, help='driver: target process id')
    parser.add_argument('--observe', action='store_true',
                        help="driver: also count the target's external_torques")
    parser.add_argument('--no-observer', action='store_true',
                        help='leave out the node with its external-torque observer on')
    arguments = parser.parse_args(argv)
    if arguments.role == 'driver':
        result = drive(arguments.rate, arguments.duration, arguments.warmup,
                       arguments.executor, arguments.target_pid, arguments.ready_timeout,
                       arguments.observe)
        print('DRIVER_JSON ' + json.dumps(result), flush=True)
        os._exit(0)
    report = run(arguments.duration, arguments.segments, arguments.rates,
                 arguments.sweep_duration, arguments.executor_duration,
                 include_node=False if arguments.no_node else None,
                 driver_executor=arguments.driver_executor,
                 relay_executor=arguments.relay_executor,
                 log=lambda line: print(line, file=sys.stderr),
                 include_observer=not arguments.no_observer)
    print(format_table(report))
    print('NODE_JSON ' + json.dumps(report['summary'], sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
